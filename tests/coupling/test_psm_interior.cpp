// Fully covered cells (the interior of a grain): with the published solid collisions they
// keep any density change made there, so a grain that cuts a no-slip plate, or spins, drives
// the "pressure" of its cells far outside that of the fluid around it (the drift that stopped
// heleshaw_paper at 1.2 N, docs/heleshaw/results.md). SolidFullyCovered relaxes their stress:
// the interior then stays within the pressure range of the open fluid.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <algorithm>

#include "coupling_test_util.hpp"

using namespace softsand;
using namespace softsand::coupling;
using namespace softsand::coupling::test;

namespace {

// A 24 x 16 x 8 channel (periodic in y), no-slip plates at z, pressure faces at x (inlet
// density rho_in) or no-slip walls there (closed box), one grain held still at x (cells) of
// radius 3.2 cells, moving with v and omega; tau = 0.6 as in the Hele-Shaw cases.
struct Channel {
  Vec3 x;
  Vec3 v = Vec3::Zero(), omega = Vec3::Zero();
  bool open = true;
  double rho_in = 1.0;
};

struct PressureRange {
  double covered_lo = 1e300, covered_hi = -1e300, open_lo = 1e300, open_hi = -1e300;  // Pa
  double mass = 0;  // sum of the lattice densities
};

PressureRange run(const Channel& ch, bool relax, int steps) {
  CouplingOptions opt;
  opt.freeze_particles = true;  // v and omega act on the fluid; the grain stays where it is
  opt.relax_fully_covered = relax;
  CoupledSystem sys = make_box({24, 16, 8}, {false, true, false}, {{ch.x, 3.2, ch.v, ch.omega}}, opt,
                               lbm::CollisionKind::trt, 0.6, false, 2650);
  const lbm::LbmUnits& units = sys.units();
  lbm::Lattice& lat = sys.lattice();
  lat.set_face(lbm::Face::z_min, 1);
  lat.set_face(lbm::Face::z_max, 1);
  if (ch.open) {
    lat.set_face(lbm::Face::x_min, lat.add_boundary({"in", lbm::BoundaryKind::pressure, ch.rho_in, {0, 0, 0}, false}));
    lat.set_face(lbm::Face::x_max, lat.add_boundary({"out", lbm::BoundaryKind::pressure, 1.0, {0, 0, 0}, false}));
  } else {
    lat.set_face(lbm::Face::x_min, 1);
    lat.set_face(lbm::Face::x_max, 1);
  }
  sys.geometry_changed();
  sys.run(steps, 0);
  const std::vector<double> eps = sys.solid_fraction(), p = sys.pressure();
  PressureRange r;
  for (std::size_t c = 0; c < p.size(); ++c) {
    if (eps[c] >= 1.0) {
      r.covered_lo = std::min(r.covered_lo, p[c]);
      r.covered_hi = std::max(r.covered_hi, p[c]);
    } else {
      r.open_lo = std::min(r.open_lo, p[c]);
      r.open_hi = std::max(r.open_hi, p[c]);
    }
    r.mass += units.pressure_to_density(p[c]);
  }
  return r;
}

}  // namespace

TEST_CASE("a grain cutting a no-slip plate in a pressure-driven flow: its interior stays within the fluid's pressures") {
  // Centre 2.5 cells above the bottom plate, radius 3.2: it cuts the plate, like the grains
  // pressed 0.05-0.15 mm into the plates of heleshaw_paper. Inlet 9 Pa.
  Channel ch;
  ch.x = Vec3(12, 8, 2.5);
  ch.rho_in = 1.003;
  const PressureRange relaxed = run(ch, true, 2000), published = run(ch, false, 2000);
  MESSAGE("relaxed: covered [", relaxed.covered_lo, ", ", relaxed.covered_hi, "] Pa, open [", relaxed.open_lo, ", ",
          relaxed.open_hi, "] Pa; SC1 in every cell: covered [", published.covered_lo, ", ", published.covered_hi,
          "] Pa");
  CHECK(relaxed.open_hi > 8.0);  // the inlet's 9 Pa reach the open fluid
  CHECK(relaxed.covered_lo >= relaxed.open_lo);
  CHECK(relaxed.covered_hi <= relaxed.open_hi);
  // The defect it replaces: the plate cells under the grain go to several times the inlet
  // pressure, of both signs (-43 / +48 Pa at 2000 steps, -83 / +88 Pa at 10,000).
  CHECK(published.covered_lo < -20.0);
  CHECK(published.covered_hi > 20.0);
}

TEST_CASE("a spinning grain in a closed box: its interior neither drains nor runs away, and mass is conserved") {
  // omega dt = 6.7e-4 (a rattler of heleshaw_paper spins at 113 rad/s: 6.6e-4 there), in
  // the middle of the gap and cutting the bottom plate.
  for (const double z : {4.0, 2.5}) {
    CAPTURE(z);
    Channel ch;
    ch.x = Vec3(12, 8, z);
    ch.open = false;
    ch.omega = Vec3(20, -20, 5);
    ch.v = Vec3(1e-4, 0, 0);
    const PressureRange a = run(ch, true, 2000), b = run(ch, true, 4000), sc1 = run(ch, false, 4000);
    MESSAGE("relaxed, 2000 / 4000 steps: covered [", a.covered_lo, ", ", a.covered_hi, "] / [", b.covered_lo, ", ",
            b.covered_hi, "] Pa, open [", b.open_lo, ", ", b.open_hi, "] Pa; SC1: covered [", sc1.covered_lo, ", ",
            sc1.covered_hi, "] Pa, open [", sc1.open_lo, ", ", sc1.open_hi, "] Pa");
    CHECK(b.covered_lo >= b.open_lo);
    CHECK(b.covered_hi <= b.open_hi);
    CHECK(b.covered_lo == doctest::Approx(a.covered_lo).epsilon(0.02));  // steady, not drifting
    // a closed box keeps its mass to round-off (both operators lose 1.8e-13 of it between
    // 2000 and 4000 steps: rounding, not the interior rule)
    CHECK(b.mass == doctest::Approx(a.mass).epsilon(1e-11));
    // SC1: the interior drains (mid-gap: -4 Pa at 4000 steps and falling linearly) or
    // splits into +-600 Pa where the grain cuts the plate
    CHECK(sc1.covered_lo < 2.0 * b.covered_lo - 1.0);
  }
}
