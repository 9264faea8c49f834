// Resting no-slip walls met by a whole run are bounced back by the stream-collide kernel
// (Run::bounce) instead of by links: the same populations, bit for bit, as the link pass
// (LatticeOptions::bounce_back_in_kernel = false), in both storage precisions, with
// pressure faces, a moving wall and an interior solid block beside them.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include "lbm/solver.hpp"

using namespace softsand;
using namespace softsand::lbm;

namespace {

// A pressure-driven channel between plates (z), a moving lid and a resting wall (y), an
// obstacle through the whole height, TRT with a body force.
struct Box {
  Lattice lat;
  explicit Box(bool in_kernel, Precision precision)
      : lat({20, 12, 6}, LatticeOptions{0, precision, in_kernel}) {
    const Flag plates = lat.add_boundary({"plates", BoundaryKind::no_slip});
    const Flag lid = lat.add_boundary({"lid", BoundaryKind::moving_wall, 1.0, {0.02, 0, 0}});
    const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.004});
    const Flag out = lat.add_boundary({"outlet", BoundaryKind::pressure, 0.996});
    lat.set_face(Face::z_min, plates);
    lat.set_face(Face::z_max, plates);
    lat.set_face(Face::y_min, plates);
    lat.set_face(Face::y_max, lid);
    lat.set_face(Face::x_min, in);
    lat.set_face(Face::x_max, out);
    lat.mark(solid_flag, [](int i, int j, int) { return i >= 8 && i < 11 && j >= 4 && j < 7; });
    lat.finalize();
    lat.set_equilibrium(1.0, {0, 0, 0});
  }
};

}  // namespace

TEST_CASE("kernel bounce-back - the populations of the link pass, bit for bit, with fewer links") {
  for (const Precision precision : {Precision::double_precision, Precision::single_precision}) {
    Box a(true, precision), b(false, precision);
    int bounced_runs = 0;
    for (const Run& r : a.lat.runs()) bounced_runs += r.bounce != 0;
    for (const Run& r : b.lat.runs()) CHECK(r.bounce == 0);
    // Every row at a plate or at the resting y wall is bounced; the lid and the pressure
    // faces keep their links.
    CHECK(bounced_runs >= 2 * 12 + 2 * 6 - 4);
    CHECK(a.lat.wall_links().size() < b.lat.wall_links().size());
    CHECK(a.lat.pressure_links().size() == b.lat.pressure_links().size());
    Solver sa(a.lat, {CollisionKind::trt, 0.7}, {1e-6, 0, 2e-7});
    Solver sb(b.lat, {CollisionKind::trt, 0.7}, {1e-6, 0, 2e-7});
    // Odd and even step counts: both parities of the AA pattern.
    for (const int steps : {1, 1, 37}) {
      sa.run(steps);
      sb.run(steps);
      int differing = 0;
      for (const Run& r : a.lat.runs())
        for (Index n = r.begin; n < r.end; ++n)
          for (int q = 0; q < Q; ++q) differing += !(a.lat.population(q, n) == b.lat.population(q, n));
      CHECK(differing == 0);
    }
    // The flow is not at rest: the comparison is of a moving state.
    double speed = 0;
    for (const Run& r : a.lat.runs())
      for (Index n = r.begin; n < r.end; ++n) {
        double f[Q], rho, ux, uy, uz;
        for (int q = 0; q < Q; ++q) f[q] = a.lat.population(q, n);
        moments(f, 0, 0, 0, rho, ux, uy, uz);
        speed = std::max(speed, std::abs(ux));
      }
    CHECK(speed > 1e-3);
  }
}
