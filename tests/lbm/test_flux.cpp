// Boundary mass fluxes (lbm/flux.hpp): the fluid's mass changes by exactly the summed
// boundary inflow in every step, transient included, and a steady channel's inflow equals
// its outflow and the analytic Poiseuille flux.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>

#include "lbm/flux.hpp"
#include "lbm/solver.hpp"

using namespace softsand::lbm;

namespace {

struct Channel {
  Lattice lat{{24, 12, 3}};
  Flag wall = 0, in = 0, out = 0, block = 0;
  double drho = 0, nu = 0;
  explicit Channel(double tau) {
    nu = (tau - 0.5) / 3.0;
    drho = 0.01;
    wall = lat.add_boundary({"plates", BoundaryKind::no_slip});
    in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.0 + 0.5 * drho});
    out = lat.add_boundary({"outlet", BoundaryKind::pressure, 1.0 - 0.5 * drho});
    lat.set_face(Face::x_min, in);
    lat.set_face(Face::x_max, out);
    lat.set_face(Face::y_min, wall);
    lat.set_face(Face::y_max, wall);
    // An obstacle of solid cells: its links are bounce-back and must carry no net mass.
    lat.mark(solid_flag, [](int i, int j, int) { return i >= 10 && i < 13 && j >= 4 && j < 7; });
  }
};

}  // namespace

TEST_CASE("Boundary inflow closes the mass balance of every step to round-off") {
  Channel c(0.8);
  Solver s(c.lat, {CollisionKind::trt, 0.8});
  c.lat.finalize();
  c.lat.set_equilibrium(1.0, {0, 0, 0});
  double m0 = fluid_mass(c.lat);
  double worst = 0;
  for (int n = 0; n < 300; ++n) {
    s.run(1);
    const auto q = boundary_inflow(c.lat);
    const double m1 = fluid_mass(c.lat);
    const double sum = q[c.wall] + q[c.in] + q[c.out] + q[solid_flag];
    worst = std::max(worst, std::abs((m1 - m0) - sum));
    CHECK(std::abs(q[c.wall]) < 1e-12);     // bounce-back returns what arrives
    CHECK(std::abs(q[solid_flag]) < 1e-12);
    m0 = m1;
  }
  // Mass is ~ 800 lattice units; the balance holds to round-off of that sum.
  CHECK(worst < 1e-11);
}

TEST_CASE("Steady pressure-driven channel: inflow equals outflow and the Poiseuille flux" * doctest::test_suite("physics")) {
  Lattice lat({40, 10, 1});
  const double tau = 0.9, nu = (tau - 0.5) / 3.0, drho = 0.004;
  const Flag wall = lat.add_boundary({"plates", BoundaryKind::no_slip});
  const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.0 + 0.5 * drho});
  const Flag out = lat.add_boundary({"outlet", BoundaryKind::pressure, 1.0 - 0.5 * drho});
  lat.set_face(Face::x_min, in);
  lat.set_face(Face::x_max, out);
  lat.set_face(Face::y_min, wall);
  lat.set_face(Face::y_max, wall);
  Solver s(lat, {CollisionKind::trt, tau});
  s.run(20000);
  const auto q = boundary_inflow(lat);
  REQUIRE(q[in] > 0);
  CHECK(q[out] == doctest::Approx(-q[in]).epsilon(1e-6));
  // Plane Poiseuille per unit depth: Q = G H^3 / (12 nu) with G = cs2 drho / L (mass flux,
  // rho ~ 1); the lattice flux includes the density, within the compressibility drho.
  const double H = 10, L = 40, G = cs2 * drho / L;
  CHECK(q[in] == doctest::Approx(G * H * H * H / (12 * nu)).epsilon(0.01));
}
