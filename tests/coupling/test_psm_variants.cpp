// The PSM variants (coupling/psm_solid_collision.hpp and the weightings): each solid
// collision conserves mass and vanishes on the solid's own equilibrium, the weightings
// have the right limits, and in a coupled scene every variant keeps the momentum
// exchange balanced, feels no force when moving with the fluid, and gives the same bits
// for 1 and 2 threads.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <tbb/global_control.h>

#include "coupling/psm_solid_collision.hpp"
#include "coupling/solid_fraction.hpp"
#include "apps/studies/verify_coupled.hpp"
#include "coupling_test_util.hpp"
#include "lbm/cell.hpp"

using namespace softsand;
using namespace softsand::coupling;
using namespace softsand::coupling::test;

namespace {
constexpr SolidCollision all_solids[] = {SolidCollision::nonequilibrium_bounce_back, SolidCollision::superposition,
                                         SolidCollision::solid_equilibrium_bounce_back};

// Omega^s of every direction for policy p, from the parts of the equilibria at (rho, u) and
// (rho, u_s), as the kernels compute it.
template <class P>
std::array<double, lbm::Q> omegas(const P& p, const double (&f)[lbm::Q], double rho, const Vec3& u, const Vec3& us) {
  EquilibriumParts fl, so;
  equilibrium_parts(rho, u.x(), u.y(), u.z(), fl);
  equilibrium_parts(rho, us.x(), us.y(), us.z(), so);
  double om[lbm::Q];
  solid_omegas(p, f, fl, so, om);
  std::array<double, lbm::Q> out{};
  for (int i = 0; i < lbm::Q; ++i) out[std::size_t(i)] = om[i];
  return out;
}

// The same from the full equilibria, as the formulas of psm_solid_collision.hpp read.
std::array<double, lbm::Q> textbook_omegas(SolidCollision sc, double tau, const double (&f)[lbm::Q],
                                           const double (&feq)[lbm::Q], const double (&feqs)[lbm::Q]) {
  std::array<double, lbm::Q> om{};
  for (int i = 0; i < lbm::Q; ++i) {
    const int o = lbm::opposite(i);
    double v = 0;
    switch (sc) {
      case SolidCollision::nonequilibrium_bounce_back: v = (f[o] - feq[o]) - (f[i] - feqs[i]); break;
      case SolidCollision::superposition: v = (feqs[i] - f[i]) + (1 - 1 / tau) * (f[i] - feq[i]); break;
      case SolidCollision::solid_equilibrium_bounce_back: v = (f[o] - feqs[o]) - (f[i] - feqs[i]); break;
    }
    om[std::size_t(i)] = v;
  }
  return om;
}
}  // namespace

TEST_CASE("solid collisions conserve mass, are their formulas, and vanish on the solid's equilibrium") {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-0.02, 0.02), noise(-1e-3, 1e-3);
  for (SolidCollision sc : all_solids) {
    const SolidPolicy policy = solid_policy(sc, 0.8);
    for (int trial = 0; trial < 20; ++trial) {
      const double rho = 1.0 + noise(gen);
      const double ux = u(gen), uy = u(gen), uz = u(gen), sx = u(gen), sy = u(gen), sz = u(gen);
      double f[lbm::Q], feq[lbm::Q], feqs[lbm::Q];
      lbm::equilibrium(rho, ux, uy, uz, feq);
      for (int i = 0; i < lbm::Q; ++i) f[i] = feq[i] + 0.05 * feq[i] * noise(gen) * 1e3;
      // the moments of f are not (rho, u) exactly, as in the kernel the density is f's own
      double rf = 0;
      for (double x : f) rf += x;
      const Vec3 uf(ux, uy, uz), usolid(sx, sy, sz);
      const auto om = std::visit([&](const auto& p) { return omegas(p, f, rf, uf, usolid); }, policy);
      double mass = 0, scale = 0;
      for (double x : om) {
        mass += x;
        scale += std::abs(x);
      }
      INFO(std::string(to_string(sc)));
      CHECK(scale > 0);
      CHECK(std::abs(mass) <= 1e-14 * rf);  // round-off of sums of O(rho) terms
      // the kernels' form on the equilibrium parts is the formula on the full equilibria
      lbm::equilibrium(rf, ux, uy, uz, feq);
      lbm::equilibrium(rf, sx, sy, sz, feqs);
      const auto ref = textbook_omegas(sc, 0.8, f, feq, feqs);
      for (int i = 0; i < lbm::Q; ++i) CHECK(std::abs(om[std::size_t(i)] - ref[std::size_t(i)]) <= 1e-15 * rf);
      // at rest relative to the solid and in its equilibrium: nothing to exchange, up to the
      // round-off of the full equilibrium e_i (an ulp of w_i rho <= 1/3 is 5.6e-17)
      double e[lbm::Q];
      lbm::equilibrium(rho, sx, sy, sz, e);
      const auto zero = std::visit([&](const auto& p) { return omegas(p, e, rho, usolid, usolid); }, policy);
      for (double x : zero) CHECK(std::abs(x) <= 1.2e-16 * rho);
    }
  }
  // superposition at tau = 1 keeps none of the fluid's non-equilibrium: Omega = feq(u_s) - f
  const auto sc2 = std::get<SolidSuperposition>(solid_policy(SolidCollision::superposition, 1.0));
  CHECK(sc2.keep == 0.0);
}

// Omega^s from a policy's linear coefficients (LinearSolid), as the dense kernel uses them.
std::array<double, lbm::Q> linear_omegas(const LinearSolid& c, const double (&f)[lbm::Q], double rho, const Vec3& u,
                                         const Vec3& us) {
  EquilibriumParts fl, so;
  equilibrium_parts(rho, u.x(), u.y(), u.z(), fl);
  equilibrium_parts(rho, us.x(), us.y(), us.z(), so);
  std::array<double, lbm::Q> om{};
  om[0] = c.even_solid * (so.even[0] - fl.even[0]) + c.even_neq * ((f[0] - lbm::w[0] * rho) - fl.even[0]);
  for (int i = 1; i <= 9; ++i) {
    const int o = lbm::opposite(i);
    const double e = 0.5 * (f[i] + f[o]) - lbm::w[i] * rho - fl.even[i], a = 0.5 * (f[i] - f[o]) - fl.odd[i];
    const double even = c.even_solid * (so.even[i] - fl.even[i]) + c.even_neq * e;
    const double odd = c.odd_solid * (so.odd[i] - fl.odd[i]) + c.odd_neq * a;
    om[std::size_t(i)] = even + odd;
    om[std::size_t(o)] = even - odd;
  }
  return om;
}

TEST_CASE("each solid collision's linear coefficients give its formula (and the fully covered rule's)") {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05), noise(-1e-2, 1e-2);
  const auto compare = [](const std::array<double, lbm::Q>& a, const std::array<double, lbm::Q>& b, double rho) {
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(b[i]));
    }
    CHECK(scale > 1e-4 * rho);  // a nonzero exchange: the comparison means something
    CHECK(worst <= 1e-15 * rho);
  };
  for (const double tau : {0.55, 0.8, 1.7}) {
    for (SolidCollision sc : all_solids) {
      INFO(std::string(to_string(sc)), " tau ", tau);
      const SolidPolicy policy = solid_policy(sc, tau);
      for (int trial = 0; trial < 10; ++trial) {
        const double rho = 1.0 + noise(gen);
        const Vec3 uf(u(gen), u(gen), u(gen)), usolid(u(gen), u(gen), u(gen));
        double f[lbm::Q];
        lbm::equilibrium(rho, uf.x(), uf.y(), uf.z(), f);
        for (double& x : f) x *= 1.0 + noise(gen);
        double rf = 0;
        for (double x : f) rf += x;
        std::visit(
            [&](const auto& p) {
              compare(linear_omegas(p.linear(), f, rf, uf, usolid), omegas(p, f, rf, uf, usolid), rf);
              // the fully covered rule, as the kernels select it where B = 1
              EquilibriumParts fl, so;
              equilibrium_parts(rf, uf.x(), uf.y(), uf.z(), fl);
              equilibrium_parts(rf, usolid.x(), usolid.y(), usolid.z(), so);
              const SolidFullyCovered inside;
              double om[lbm::Q];
              solid_omegas(p, inside, true, f, fl, so, om);
              std::array<double, lbm::Q> ref{};
              std::copy(std::begin(om), std::end(om), ref.begin());
              compare(linear_omegas(inside.linear(), f, rf, uf, usolid), ref, rf);
            },
            policy);
      }
    }
  }
}

TEST_CASE("weightings: B(0) = 0 and B(1) = 1 at every tau - B = eps is the identity") {
  for (double tau : {0.5001, 0.6, 1.0, 2.0, 5.0}) {
    CHECK(psm_weight(0.0, tau, Weighting::noble_torczynski) == 0.0);
    CHECK(psm_weight(1.0, tau, Weighting::noble_torczynski) == doctest::Approx(1.0).epsilon(1e-15));
    for (double eps : {0.1, 0.5, 0.9}) {
      CHECK(psm_weight(eps, tau, Weighting::solid_fraction) == eps);
      const double b = psm_weight(eps, tau, Weighting::noble_torczynski);
      CHECK(b > 0);
      CHECK(b < 1);
      CHECK(b < eps);  // NT: B / eps = (tau - 1/2) / (1 - eps + tau - 1/2) < 1
    }
  }
}

TEST_CASE("every solid collision: momentum exchange balanced - Galilean - thread-count independent") {
  for (SolidCollision sc : all_solids) {
    INFO(std::string(to_string(sc)));
    CouplingOptions opt;
    opt.freeze_particles = true;
    opt.solid_collision = sc;
    // two overlapping spheres (the exact per-entry code) and a third (the dense code)
    std::vector<Sphere> sp = {{Vec3(6.2, 7.0, 8.0), 2.6, Vec3(0.02, 0, 0), Vec3(0, 0, 50)},
                              {Vec3(10.6, 7.3, 8.1), 2.4, Vec3(-0.01, 0.01, 0), Vec3(30, 0, 0)},
                              {Vec3(8.0, 12.5, 8.0), 2.0, Vec3(0, 0, 0.01)}};
    CoupledSystem sys = make_cube(16, sp, opt, lbm::CollisionKind::trt, 0.8);
    double fscale = 0, worst = 0;
    for (int s = 0; s < 15; ++s) {
      sys.step();
      Vec3 F = Vec3::Zero();
      for (const Vec3& f : sys.hydro_force()) F += f;
      fscale = std::max(fscale, sys.hydro_force()[0].norm());
      worst = std::max(worst, (sys.fluid_reaction() + F).norm());
    }
    CHECK(fscale > 0);
    CHECK(worst <= 1e-12 * fscale);

    // moving with the fluid: no force
    const Vec3 U(0.01, -0.004, 0.002);
    CouplingOptions free;
    free.solid_collision = sc;
    CoupledSystem g = make_cube(20, {{Vec3(8.3, 7.9, 8.1), 3.2, U}}, free, lbm::CollisionKind::trt, 0.8);
    const double ul = g.units().velocity_to_lattice(1.0);
    g.lattice().set_equilibrium(1.0, {U.x() * ul, U.y() * ul, U.z() * ul});
    const double stokes = 6 * std::numbers::pi * test_rho * test_nu * 3.2 * test_dx * U.norm();
    double gworst = 0;
    for (int s = 0; s < 30; ++s) {
      g.step();
      gworst = std::max(gworst, g.hydro_force()[0].norm() / stokes);
    }
    CHECK(gworst < 1e-10);

    auto run = [&](int threads) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
      CouplingOptions o;
      o.solid_collision = sc;
      CoupledSystem t = make_cube(20, {{Vec3(5.2, 6.0, 8.0), 2.6, Vec3(0.02, 0, 0), Vec3(0, 0, 50)},
                                       {Vec3(11.6, 10.3, 8.1), 2.4, Vec3(-0.01, 0.01, 0)}},
                                  o, lbm::CollisionKind::trt, 0.8);
      t.run(10);
      return std::make_pair(t.hydro_force(), t.lattice().save_populations());
    };
    const auto a = run(1), b = run(2);
    CHECK(a.first == b.first);
    CHECK(a.second == b.second);
  }
}

TEST_CASE("the variants give different drags - the default is the original kernel") {
  // a coarse, quick point (6 cells per diameter, c = 0.125): the three solid collisions
  // are distinct operators (different drag), and SC1 through the policy is bitwise the
  // drag of the default case
  DragCase c;
  c.cells_per_diameter = 6;
  c.solid_fraction = 0.125;
  c.max_steps = 2000;
  const DragResult def = drag_simple_cubic(c);
  c.solid_collision = SolidCollision::nonequilibrium_bounce_back;
  CHECK(drag_simple_cubic(c).K == def.K);
  c.solid_collision = SolidCollision::superposition;
  const double k2 = drag_simple_cubic(c).K;
  c.solid_collision = SolidCollision::solid_equilibrium_bounce_back;
  const double k3 = drag_simple_cubic(c).K;
  std::printf("drag K at 6 cells/d, c = 0.125: SC1 %.4f, SC2 %.4f, SC3 %.4f (Zick & Homsy %.4f)\n", def.K, k2, k3,
              def.K_ref);
  CHECK(std::abs(k2 / def.K - 1) > 1e-4);
  CHECK(std::abs(k3 / def.K - 1) > 1e-4);
  CHECK(std::isfinite(k2));
  CHECK(std::isfinite(k3));
}

TEST_CASE("SC3 on a fixed array - 8 cells per diameter - c = 0.125 - within 5% of Zick & Homsy and closer than SC1" *
          doctest::test_suite("physics")) {
  // measured: SC1 -13.6%, SC3 -2.6% (docs/verify/psm_variants.md); bounds with margin
  DragCase c;
  c.cells_per_diameter = 8;
  c.solid_fraction = 0.125;
  const DragResult sc1 = drag_simple_cubic(c);
  c.solid_collision = SolidCollision::solid_equilibrium_bounce_back;
  const DragResult sc3 = drag_simple_cubic(c);
  std::printf("drag at 8 cells/d, c = 0.125: SC1 %+.2f%%, SC3 %+.2f%%\n", 100 * sc1.error, 100 * sc3.error);
  CHECK(sc1.converged);
  CHECK(sc3.converged);
  CHECK(std::abs(sc3.error) < 0.05);
  CHECK(std::abs(sc3.error) < 0.5 * std::abs(sc1.error));
}

TEST_SUITE_END();
