// Fast versions of the verify-level studies: stiff case verdict, packing permeability.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cstdio>

#include "apps/studies/verify_coupled.hpp"

using namespace softsand::coupling;

TEST_CASE("stiff case: the paper's 0.1 cP fluid at 6 cells per diameter and 3 kPa is refused - with the reason") {
  const StiffCaseReport r = stiff_case({});
  std::fputs(r.text.c_str(), stdout);
  CHECK(r.tau - 0.5 < 1e-4);  // acoustic scaling at Mach 0.1
  CHECK(r.tau - 0.5 > 1e-5);
  CHECK(r.refused);
  CHECK(r.cell_reynolds > 1000);
  CHECK(r.b_half < 1e-4);
  CHECK(r.text.find("cell Reynolds") != std::string::npos);
  CHECK(r.dx_for_stability < r.dx);
  // The documented change of fluid (docs/heleshaw/results.md, "The fluid"): a viscosity that passes at this dx.
  StiffCaseInput in;
  in.viscosity = 1.2 * r.viscosity_for_stability;
  const StiffCaseReport ok = stiff_case(in);
  CHECK(ok.cell_reynolds < 1500);
}

TEST_CASE("permeability of a fixed jittered FCC pack (porosity 0.38) against Kozeny-Carman - 8 cells per diameter" * doctest::test_suite("physics")) {
  // Measured: k / k_KC = 2.13 at 8, 1.46 at 12, 1.13 at 16 cells per diameter (the PSM
  // drag deficit at coarse resolution, plus an ordered pack). A regression bound.
  const PermeabilityResult r = packing_permeability({});
  std::printf("permeability d=8: porosity %.3f, k/k_KC %.3f, %d steps, %.2f s\n", r.porosity, r.ratio, r.steps,
              r.seconds);
  CHECK(r.converged);
  CHECK(r.ratio > 1.0);
  CHECK(r.ratio < 2.5);
  // seepage force: the grains' summed drag balances the body force the PSM applies (to the
  // steady-state tolerance) and exceeds the pressure drop's g n V (measured 1.21: partly
  // covered cells are driven as fluid)
  std::printf("seepage: drag / applied %.7f, drag / (g n V) %.4f\n", r.drag_over_applied, r.drag_over_pressure);
  CHECK(std::abs(r.drag_over_applied - 1) < 1e-4);
  CHECK(r.drag_over_pressure > 1.0);
  CHECK(r.drag_over_pressure < 1.4);
}
