#pragma once
// Small coupled scenes for the tests: a periodic cube of L^3 cells with spheres.
#include <vector>

#include "coupling/coupled_system.hpp"

namespace softsand::coupling::test {

struct Sphere {
  Vec3 x;      // cells (lattice coordinates)
  double r;    // cells
  Vec3 v = Vec3::Zero();      // m/s
  Vec3 omega = Vec3::Zero();  // rad/s
};

inline constexpr double test_dx = 1e-4, test_nu = 1e-5, test_rho = 1000;

inline CoupledSystem make_cube(int L, const std::vector<Sphere>& spheres, CouplingOptions opt = {},
                               lbm::CollisionKind kind = lbm::CollisionKind::trt, double tau = 0.8,
                               bool gravity = false) {
  const double dx = test_dx;
  const lbm::LbmUnits units = lbm::LbmUnits::from_tau(dx, tau, test_nu, test_rho);
  dem::Domain dom;
  dom.hi = Vec3::Constant(L * dx);
  dom.periodic = {true, true, true};
  dem::DemSettings ds;
  ds.gravity = gravity;
  ds.skin = 0.1 * dx;
  dem::Material m;
  m.density = 2500;
  m.restitution = 0.5;
  dem::DemSystem dem(dom, dem::MaterialTable({m}), ds);
  for (const Sphere& s : spheres) dem.add_particle(-1, 0, s.x * dx, s.r * dx, s.v, s.omega);
  lbm::CollisionParams cp;
  cp.kind = kind;
  cp.tau = tau;
  CoupledSystem sys(std::move(dem), {L, L, L}, units, cp, opt);
  sys.lattice().set_equilibrium(1.0, {0, 0, 0});
  return sys;
}

}  // namespace softsand::coupling::test
