#pragma once
// SIGINT/SIGTERM. In a time loop the handler only sets a flag; the loop polls it once a
// step is complete (its output row written, its end tests done), writes a checkpoint and
// leaves with exit code 130. During setup (inserting or reading grains, loading a
// checkpoint), where there is nothing to checkpoint yet, a signal ends the process at once
// with exit code 130 (SetupPhase).
#include <string_view>

namespace softsand {

void install_interrupt_handlers();
bool interrupt_requested();

// The poll of a time loop: true when SIGINT/SIGTERM arrived, or, for tests only, when the
// environment variable SOFTSAND_TEST_INTERRUPT_AT="<stage>:<step>" names this stage and
// this step (the stage's own step count): the flag is then raised as a signal would, so
// that tests interrupt a run at an exact step instead of after a wall-clock delay.
bool interrupt_after_step(std::string_view stage, long long step);

// While one exists, SIGINT/SIGTERM exit the process at once with code 130 (a message on
// stderr; nothing is written). A signal that arrived before is honoured on construction.
// For tests only: raises SIGINT when SOFTSAND_TEST_INTERRUPT_AT names `point` (e.g. "setup").
void raise_test_interrupt(std::string_view point);

class SetupPhase {
 public:
  SetupPhase();
  ~SetupPhase();
  SetupPhase(const SetupPhase&) = delete;
  SetupPhase& operator=(const SetupPhase&) = delete;
};

}  // namespace softsand
