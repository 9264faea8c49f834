// Taylor-Green vortex: the 2-D decay rate against the analytic one (all operators), and
// the stiff extreme case tau = 0.5 + 1e-4 in the 3-D vortex at cell Reynolds numbers of
// the paper's 0.1 cP injection (10^2 .. 10^3): which operators stay bounded, and that the
// unstable ones are caught by the watchdog with the cell, the step and a cause.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <optional>
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "lbm/fields.hpp"
#include "lbm/solver.hpp"
#include "apps/studies/taylor_green.hpp"

using namespace softsand;
using namespace softsand::lbm;

namespace {

// Measured viscosity from the energy decay of the 2-D vortex (lbm/taylor_green.hpp).
double measured_viscosity(CollisionParams p, int N) { return measure_taylor_green_decay(p, N).viscosity; }

}  // namespace

TEST_CASE("Taylor-Green 2-D: decay rate matches 2 nu k^2, second order" * doctest::test_suite("physics")) {
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    const CollisionParams p{kind, 0.8, 3.0 / 16.0};
    const double nu = (p.tau - 0.5) / 3.0;
    const double e16 = std::abs(measured_viscosity(p, 16) / nu - 1.0);
    const double e32 = std::abs(measured_viscosity(p, 32) / nu - 1.0);
    const double e64 = std::abs(measured_viscosity(p, 64) / nu - 1.0);
    std::printf("Taylor-Green %s tau=0.8: |nu_measured/nu - 1| N=16 %.3e, 32 %.3e, 64 %.3e;"
                " order %.2f %.2f\n",
                to_string(kind), e16, e32, e64, std::log2(e16 / e32), std::log2(e32 / e64));
    CHECK(e32 < 5e-3);
    CHECK(e64 < 1.5e-3);
    if (kind == CollisionKind::trt) {
      // TRT (Lambda = 3/16) is ten times closer already at N = 16 and reaches a floor of
      // ~1e-4 (start-up transient and O(u^2)), so its order is not measurable here.
      CHECK(e16 < 1e-3);
      CHECK(e64 < 2e-4);
    } else {
      CHECK(std::log2(e16 / e32) > 1.7);
      CHECK(std::log2(e32 / e64) > 1.7);
    }
  }
}

namespace {

struct StiffOutcome {
  bool caught = false;
  Index step = 0;          // step of the failing scan, or the steps run
  double energy_ratio = 0; // E(end)/E(0) when bounded
  double max_speed = 0;    // max |u| at the end when bounded
  std::string message;
  std::optional<CollisionKind> suggested;  // the watchdog's structured hint
};

// 3-D Taylor-Green vortex, 24^3 periodic, tau = 0.5 + 1e-4 (nu = 3.3e-5), cell Reynolds
// number u0/nu; watchdog every 50 steps.
StiffOutcome stiff_run(CollisionKind kind, double u0, int steps) {
  const int N = 24;
  Lattice lat({N, N, N});
  const double k = 2.0 * M_PI / N;
  lat.set_equilibrium([](int, int, int) { return 1.0; },
                      [&](int i, int j, int l) {
                        const double x = k * (i + 0.5), y = k * (j + 0.5), z = k * (l + 0.5);
                        return std::array<double, 3>{
                            u0 * std::sin(x) * std::cos(y) * std::cos(z),
                            -u0 * std::cos(x) * std::sin(y) * std::cos(z), 0.0};
                      });
  Solver s(lat, {kind, 0.5 + 1e-4, 3.0 / 16.0}, {0, 0, 0}, {50, 0.5, 0.4});
  const double e0 = kinetic_energy(lat);
  StiffOutcome out;
  try {
    s.run(steps);
    out.step = s.steps_done();
    out.energy_ratio = kinetic_energy(lat) / e0;
    const auto m = lattice_moments(lat, {0, 0, 0});
    for (std::size_t c = 0; c < m.ux.size(); ++c)
      out.max_speed = std::max(
          out.max_speed, std::sqrt(m.ux[c] * m.ux[c] + m.uy[c] * m.uy[c] + m.uz[c] * m.uz[c]));
  } catch (const WatchdogError& e) {
    out.caught = true;
    out.step = s.steps_done();
    out.message = e.what();
    out.suggested = e.report().suggested_collision;
  } catch (const InstabilityError& e) {
    out.caught = true;
    out.step = s.steps_done();
    out.message = e.what();
  }
  std::printf("stiff tau=0.5+1e-4 Re_cell=%.0f %-11s: %s at step %lld", u0 / (1e-4 / 3.0),
              to_string(kind), out.caught ? "caught" : "bounded", (long long)out.step);
  if (!out.caught) std::printf(", E/E0 = %.3f, max|u|/u0 = %.3f", out.energy_ratio, out.max_speed / u0);
  std::printf("\n");
  return out;
}

}  // namespace

TEST_CASE("stiff: tau = 0.5 + 1e-4, Re_cell = 1500: only the regularized operator is bounded" * doctest::test_suite("physics")) {
  const double u0 = 0.05;
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt}) {
    const StiffOutcome o = stiff_run(kind, u0, 2000);
    CHECK(o.caught);
    CHECK(o.message.find("cell (") != std::string::npos);
    CHECK(o.message.find("step") != std::string::npos);
    CHECK(o.message.find("the regularized operator") != std::string::npos);
    CHECK(o.suggested == CollisionKind::regularized);
  }
  const StiffOutcome r = stiff_run(CollisionKind::regularized, u0, 2000);
  CHECK_FALSE(r.caught);
  CHECK(r.energy_ratio < 1.0);
  CHECK(r.max_speed < u0);
}

TEST_CASE("stiff: tau = 0.5 + 1e-4, Re_cell = 300: BGK and TRT caught, regularized bounded" * doctest::test_suite("physics")) {
  const double u0 = 0.01;
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt}) {
    const StiffOutcome o = stiff_run(kind, u0, 4000);
    CHECK(o.caught);
  }
  const StiffOutcome r = stiff_run(CollisionKind::regularized, u0, 4000);
  CHECK_FALSE(r.caught);
  CHECK(r.energy_ratio < 1.0);
  CHECK(r.max_speed < u0);
}
