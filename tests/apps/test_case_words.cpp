// The case-file words apps add to the libraries' errors: the libraries name no key or
// command; a watchdog error that reaches the stage loop gains them.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include "apps/case_words.hpp"
#include "apps/stage_runner.hpp"
#include "lbm/stability.hpp"

#include <string>

using namespace softsand;
using namespace softsand::app;

namespace {

// One step that throws what the libraries' watchdogs throw.
template <class Throw>
struct ThrowingStepper : Stepper {
  Throw do_throw;
  explicit ThrowingStepper(Throw t) : do_throw(t) {}
  void step() override { do_throw(); }
  double time() const override { return 0; }
  double step_size() const override { return 0.1; }
};

template <class Throw>
std::string stage_error(Throw t) {
  ThrowingStepper<Throw> s(t);
  Index n = 0;
  try {
    run_stage_loop("s", n, false, s, {}, {});
  } catch (const InstabilityError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a DEM watchdog error gains the command and key that set the time step") {
  const std::string m = stage_error([] { throw dem::WatchdogError("dem watchdog: reduce dt (recommend_time_step() gives the limit)."); });
  CHECK(m.find("dem watchdog: reduce dt") == 0);
  CHECK(m.find("`softsand check`") != std::string::npos);
  CHECK(m.find("time.dt") != std::string::npos);
}

TEST_CASE("an LBM watchdog error with a suggested operator gains its case key") {
  lbm::WatchdogReport r;
  r.ok = false;
  r.message = "LBM instability: use the regularized operator";
  r.suggested_collision = lbm::CollisionKind::regularized;
  const std::string m = stage_error([r] { throw lbm::WatchdogError(r); });
  CHECK(m.find("LBM instability: use the regularized operator") == 0);
  CHECK(m.find("collision: regularized") != std::string::npos);
  r.suggested_collision.reset();
  CHECK(stage_error([r] { throw lbm::WatchdogError(r); }) == r.message);  // nothing to add
  CHECK(stage_error([] { throw InstabilityError("other"); }) == "other");
}

TEST_CASE("the stability report names operators in library words or in case words") {
  lbm::StabilityIssue i{lbm::Severity::warning, "p", "reduce dt", {lbm::CollisionKind::trt}, " (Lambda = 3/16)"};
  CHECK(i.advice_text() == "reduce dt, or use the trt operator (Lambda = 3/16)");
  CHECK(i.advice_text(collision_key_words) == "reduce dt, or use collision: trt (Lambda = 3/16)");
  lbm::StabilityIssue j{lbm::Severity::warning, "p", "", {lbm::CollisionKind::trt, lbm::CollisionKind::regularized}, ""};
  CHECK(j.advice_text(collision_key_words) == "use collision: trt or regularized");
}

TEST_SUITE_END();
