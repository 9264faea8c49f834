#include "core/signals.hpp"

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace softsand {
namespace {
std::atomic<bool> g_interrupted{false};
std::atomic<bool> g_exit_at_once{false};

extern "C" void on_signal(int) {
  if (g_exit_at_once.load()) {
    // Async-signal-safe only: write(2) and _exit(2).
    static const char msg[] = "\ninterrupted during setup (nothing to checkpoint yet); exit code 130\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(130);
  }
  g_interrupted.store(true);
}

// The test-only trigger SOFTSAND_TEST_INTERRUPT_AT, read once.
struct TestTrigger {
  std::string stage;
  long long step = -1;
  std::string point;  // a named point outside the time loops
};
const TestTrigger& test_trigger() {
  static const TestTrigger t = [] {
    TestTrigger r;
    const char* v = std::getenv("SOFTSAND_TEST_INTERRUPT_AT");
    if (!v) return r;
    const std::string s(v);
    const auto colon = s.rfind(':');
    if (colon == std::string::npos) {
      r.point = s;
      return r;
    }
    char* end = nullptr;
    const long long n = std::strtoll(s.c_str() + colon + 1, &end, 10);
    if (end && *end == '\0' && colon + 1 < s.size()) r.stage = s.substr(0, colon), r.step = n;
    return r;
  }();
  return t;
}
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool interrupt_requested() { return g_interrupted.load(std::memory_order_relaxed); }

bool interrupt_after_step(std::string_view stage, long long step) {
  const TestTrigger& t = test_trigger();
  if (t.step >= 0 && t.step == step && t.stage == stage) g_interrupted.store(true);
  return interrupt_requested();
}

void raise_test_interrupt(std::string_view point) {
  if (!test_trigger().point.empty() && test_trigger().point == point) std::raise(SIGINT);
}

SetupPhase::SetupPhase() {
  g_exit_at_once.store(true);
  if (g_interrupted.load()) on_signal(SIGINT);
}
SetupPhase::~SetupPhase() { g_exit_at_once.store(false); }

}  // namespace softsand
