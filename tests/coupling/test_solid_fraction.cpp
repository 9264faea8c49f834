// Solid fraction of cells from spheres, the PSM weighting, sub-cycling plan.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "coupling/solid_fraction.hpp"
#include "coupling/subcycling.hpp"

using namespace softsand;
using namespace softsand::coupling;

namespace {
double cover_volume(const std::array<double, 3>& p, double r, int samples, const GridShape& g) {
  std::vector<CellCover> out;
  sphere_cover(p, r, g, samples, out);
  double v = 0;
  for (const auto& c : out) v += c.eps;
  return v;
}
}  // namespace

TEST_CASE("sphere volume summed over cells is within 1% at 6 cells per diameter") {
  GridShape g;
  g.n = {20, 20, 20};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(9.0, 11.0);
  const double r = 3.0, exact = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  for (int samples : {4, 6}) {
    double worst = 0;
    for (int t = 0; t < 50; ++t) {
      const double v = cover_volume({u(rng), u(rng), u(rng)}, r, samples, g);
      worst = std::max(worst, std::abs(v / exact - 1));
    }
    std::printf("solid fraction: %d^3 samples, worst volume error at d = 6 dx: %.3f%%\n", samples, 100 * worst);
    CHECK(worst < (samples == 6 ? 0.003 : 0.008));
  }
}

TEST_CASE("cells fully inside get eps = 1 - fractions in (0 1) - periodic wrap keeps the volume") {
  GridShape g;
  g.n = {10, 10, 10};
  std::vector<CellCover> out;
  sphere_cover({0.3, 5.0, 9.9}, 2.5, g, 6, out);  // crosses two periodic faces
  double v = 0;
  bool centre_full = false;
  for (const auto& c : out) {
    CHECK(c.eps > 0);
    CHECK(c.eps <= 1);
    for (int a = 0; a < 3; ++a) {
      CHECK(c.ijk[a] >= 0);
      CHECK(c.ijk[a] < 10);
    }
    if (c.ijk == std::array<int, 3>{0, 5, 9}) centre_full = c.eps == 1.0;
    v += c.eps;
  }
  CHECK(centre_full);
  CHECK(v == doctest::Approx(4.0 / 3.0 * std::numbers::pi * 2.5 * 2.5 * 2.5).epsilon(0.01));
  // non-periodic: the part outside is dropped
  g.periodic = {false, false, false};
  out.clear();
  sphere_cover({0.0, 5.0, 5.0}, 2.5, g, 6, out);
  double half = 0;
  for (const auto& c : out) half += c.eps;
  CHECK(half == doctest::Approx(0.5 * 4.0 / 3.0 * std::numbers::pi * 2.5 * 2.5 * 2.5).epsilon(0.02));
}

TEST_CASE("Noble-Torczynski weighting") {
  CHECK(psm_weight(0.0, 0.8, Weighting::noble_torczynski) == 0.0);
  CHECK(psm_weight(1.0, 0.8, Weighting::noble_torczynski) == doctest::Approx(1.0));
  // B = eps (tau - 1/2) / ((1 - eps) + tau - 1/2): at tau = 1, eps = 0.5: 0.25 / 1 = 0.25
  CHECK(psm_weight(0.5, 1.0, Weighting::noble_torczynski) == doctest::Approx(0.25));
  CHECK(psm_weight(0.5, 1.0, Weighting::solid_fraction) == 0.5);
  // tau -> 1/2: B -> 0 in partial cells (the stiff case), 1 in full cells
  CHECK(psm_weight(0.5, 0.5001, Weighting::noble_torczynski) < 1e-3);
}

TEST_CASE("sub-cycling: N chosen from the two time steps - warning below 6 cells per diameter") {
  SubcyclingInput in;
  in.dt_lbm = 1e-5;
  in.dt_dem_recommended = 3e-6;
  in.dt_dem_limit = 4.3e-6;
  in.dx = 1e-4;
  in.mean_diameter = 5e-4;
  in.min_diameter = 4e-4;
  const SubcyclingReport r = plan_subcycling(in);
  CHECK(r.substeps == 4);
  CHECK(r.dt_dem == doctest::Approx(2.5e-6));
  CHECK(r.cells_per_diameter == doctest::Approx(5.0));
  CHECK(r.under_resolved);
  CHECK(r.text.find("warning: fewer than 6 cells") != std::string::npos);
  CHECK(r.text.find("ratio") != std::string::npos);
  in.substeps = 2;  // 5e-6 > limit
  CHECK_THROWS_AS(plan_subcycling(in), InputError);
  in.substeps = 3;  // 3.3e-6: stable, above the recommended value
  in.mean_diameter = 8e-4;
  const SubcyclingReport r3 = plan_subcycling(in);
  CHECK(r3.substeps == 3);
  CHECK(!r3.under_resolved);
  CHECK(r3.text.find("above the recommended") != std::string::npos);
}
