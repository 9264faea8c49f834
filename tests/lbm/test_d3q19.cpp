// Unit tests of the velocity set, the equilibrium, the moments and the collision
// operators' conservation laws.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>

#include "lbm/collision_table.hpp"

using namespace softsand::lbm;

TEST_CASE("D3Q19 velocity set: weights, isotropy, opposites") {
  double sw = 0, sxx = 0, sxy = 0, sxxyy = 0, sxxxx = 0;
  for (int i = 0; i < Q; ++i) {
    sw += w[i];
    sxx += w[i] * cx[i] * cx[i];
    sxy += w[i] * cx[i] * cy[i];
    sxxyy += w[i] * cx[i] * cx[i] * cy[i] * cy[i];
    sxxxx += w[i] * cx[i] * cx[i] * cx[i] * cx[i];
    const int o = opposite(i);
    CHECK(cx[o] == -cx[i]);
    CHECK(cy[o] == -cy[i]);
    CHECK(cz[o] == -cz[i]);
    CHECK(opposite(o) == i);
  }
  CHECK(sw == doctest::Approx(1.0));
  CHECK(sxx == doctest::Approx(cs2));
  CHECK(sxy == doctest::Approx(0.0));
  CHECK(sxxyy == doctest::Approx(cs2 * cs2));
  CHECK(sxxxx == doctest::Approx(3 * cs2 * cs2));
}

TEST_CASE("cdot and moments agree with the plain sums") {
  const double x = 0.3, y = -0.7, z = 1.9;
  double dots[Q];
  static_for<Q>([&](auto I) { dots[I] = cdot<I>(x, y, z); });
  double f[Q];
  for (int i = 0; i < Q; ++i) {
    CHECK(dots[i] == doctest::Approx(cx[i] * x + cy[i] * y + cz[i] * z));
    f[i] = 0.05 + 0.01 * i;
  }
  double rho, ux, uy, uz;
  moments(f, 0.02, -0.04, 0.06, rho, ux, uy, uz);
  double r = 0, jx = 0, jy = 0, jz = 0;
  for (int i = 0; i < Q; ++i) {
    r += f[i];
    jx += cx[i] * f[i];
    jy += cy[i] * f[i];
    jz += cz[i] * f[i];
  }
  CHECK(rho == doctest::Approx(r));
  CHECK(ux == doctest::Approx((jx + 0.01) / r));
  CHECK(uy == doctest::Approx((jy - 0.02) / r));
  CHECK(uz == doctest::Approx((jz + 0.03) / r));
}

TEST_CASE("equilibrium has the prescribed density and momentum") {
  double feq[Q];
  equilibrium(1.1, 0.05, -0.02, 0.03, feq);
  double rho, ux, uy, uz;
  moments(feq, 0, 0, 0, rho, ux, uy, uz);
  CHECK(rho == doctest::Approx(1.1).epsilon(1e-14));
  CHECK(ux == doctest::Approx(0.05).epsilon(1e-13));
  CHECK(uy == doctest::Approx(-0.02).epsilon(1e-13));
  CHECK(uz == doctest::Approx(0.03).epsilon(1e-13));
}

namespace {
template <class Op>
void check_conservation(const Op& op, bool forced) {
  Cell c;
  for (int i = 0; i < Q; ++i) c.f[i] = w[i] * (1.0 + 0.1 * std::sin(1.0 + i));
  c.Fx = forced ? 1e-3 : 0;
  c.Fy = forced ? -2e-3 : 0;
  c.Fz = forced ? 5e-4 : 0;
  moments(c.f, c.Fx, c.Fy, c.Fz, c.rho, c.ux, c.uy, c.uz);
  const double rho0 = c.rho, jx0 = c.rho * c.ux, jy0 = c.rho * c.uy, jz0 = c.rho * c.uz;
  c.n = 0;
  if (forced) op.template collide<true>(c);
  else op.template collide<false>(c);
  double rho, ux, uy, uz;
  // Post-collision momentum is rho u + F/2.
  moments(c.f, -c.Fx, -c.Fy, -c.Fz, rho, ux, uy, uz);
  CHECK(rho == doctest::Approx(rho0).epsilon(1e-14));
  CHECK(rho * ux == doctest::Approx(jx0).epsilon(1e-12));
  CHECK(rho * uy == doctest::Approx(jy0).epsilon(1e-12));
  CHECK(rho * uz == doctest::Approx(jz0).epsilon(1e-12));
}
}  // namespace

TEST_CASE("collision operators conserve mass and momentum (Guo: + F)") {
  for (bool forced : {false, true}) {
    check_conservation(Bgk(0.7), forced);
    check_conservation(Trt(0.7, 3.0 / 16), forced);
    check_conservation(Regularized(0.7), forced);
  }
}

TEST_CASE("TRT with Lambda = (tau - 1/2)^2 equals BGK, regularized at tau = 1 equals BGK") {
  const double tau = 0.9;
  Cell a;
  for (int i = 0; i < Q; ++i) a.f[i] = w[i] * (1.0 + 0.2 * std::cos(3.0 * i));
  a.Fx = 1e-3;
  a.Fy = 2e-4;
  a.Fz = -3e-4;
  moments(a.f, a.Fx, a.Fy, a.Fz, a.rho, a.ux, a.uy, a.uz);
  a.n = 0;
  Cell b = a, r = a, s = a;
  Bgk(tau).collide<true>(a);
  Trt(tau, (tau - 0.5) * (tau - 0.5)).collide<true>(b);
  for (int i = 0; i < Q; ++i) CHECK(b.f[i] == doctest::Approx(a.f[i]).epsilon(1e-13));
  Bgk(1.0).collide<true>(r);
  Regularized(1.0).collide<true>(s);
  for (int i = 0; i < Q; ++i) CHECK(s.f[i] == doctest::Approx(r.f[i]).epsilon(1e-13));
}
