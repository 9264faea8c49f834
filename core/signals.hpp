#pragma once
// SIGINT/SIGTERM: the handler only sets a flag; time loops poll it, write a checkpoint and
// leave with exit code 130.
namespace softsand {
void install_interrupt_handlers();
bool interrupt_requested();
}  // namespace softsand
