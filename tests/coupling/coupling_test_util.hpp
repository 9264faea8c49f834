#pragma once
// Small coupled scenes for the tests: a periodic cube of L^3 cells with spheres.
#include <array>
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

// A box of n cells (periodic along the axes of `periodic` for the DEM; the lattice's faces
// stay periodic until set), spheres in cells, density 2500 kg/m^3 unless given.
inline CoupledSystem make_box(std::array<int, 3> n, std::array<bool, 3> periodic, const std::vector<Sphere>& spheres,
                              CouplingOptions opt = {}, lbm::CollisionKind kind = lbm::CollisionKind::trt,
                              double tau = 0.8, bool gravity = false, double grain_density = 2500) {
  const double dx = test_dx;
  const lbm::LbmUnits units = lbm::LbmUnits::from_tau(dx, tau, test_nu, test_rho);
  dem::Domain dom;
  for (int a = 0; a < 3; ++a) {  // a closed axis gets one cell of room beyond the lattice
    dom.lo[a] = periodic[std::size_t(a)] ? 0.0 : -dx;
    dom.hi[a] = (n[std::size_t(a)] + (periodic[std::size_t(a)] ? 0 : 1)) * dx;
  }
  dom.periodic = periodic;
  dem::DemSettings ds;
  ds.gravity = gravity;
  ds.skin = 0.1 * dx;
  dem::Material m;
  m.density = grain_density;
  m.restitution = 0.5;
  dem::DemSystem dem(dom, dem::MaterialTable({m}), ds);
  for (const Sphere& s : spheres) dem.add_particle(-1, 0, s.x * dx, s.r * dx, s.v, s.omega);
  lbm::CollisionParams cp;
  cp.kind = kind;
  cp.tau = tau;
  CoupledSystem sys(std::move(dem), {n[0], n[1], n[2]}, units, cp, opt);
  sys.lattice().set_equilibrium(1.0, {0, 0, 0});
  return sys;
}

inline CoupledSystem make_cube(int L, const std::vector<Sphere>& spheres, CouplingOptions opt = {},
                               lbm::CollisionKind kind = lbm::CollisionKind::trt, double tau = 0.8,
                               bool gravity = false) {
  return make_box({L, L, L}, {true, true, true}, spheres, opt, kind, tau, gravity);
}

}  // namespace softsand::coupling::test
