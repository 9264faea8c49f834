// Poiseuille flow between plates at y = -1/2 and y = H - 1/2 (half-way bounce-back on the
// ghost layers), driven by a body force or by a pressure difference (anti-bounce-back at
// x = -1/2 and x = L - 1/2). Error against the analytic parabola and observed order over
// three resolutions at fixed tau and Mach (diffusive scaling).
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <cstdio>
#include <vector>

#include "lbm/fields.hpp"
#include "lbm/solver.hpp"

using namespace softsand::lbm;

namespace {

// Runs until the velocity profile changes by less than tol (relative) over `chunk` steps.
void run_to_steady(Solver& s, double tol, int chunk, int max_steps) {
  std::vector<double> prev;
  for (int done = 0; done < max_steps; done += chunk) {
    s.run(chunk);
    const auto m = lattice_moments(s.lattice(), s.body_force());
    double umax = 0, diff = 0;
    for (std::size_t c = 0; c < m.ux.size(); ++c) {
      umax = std::max(umax, std::abs(m.ux[c]));
      if (!prev.empty()) diff = std::max(diff, std::abs(m.ux[c] - prev[c]));
    }
    if (!prev.empty() && diff <= tol * umax) return;
    prev = m.ux;
  }
  FAIL("no steady state within " << max_steps << " steps");
}

double rel_l2(const std::vector<double>& num, const std::vector<double>& ref) {
  double e = 0, r = 0;
  for (std::size_t i = 0; i < num.size(); ++i) {
    e += (num[i] - ref[i]) * (num[i] - ref[i]);
    r += ref[i] * ref[i];
  }
  return std::sqrt(e / r);
}

// Force-driven: lattice 1 x H x 1, periodic in x and z. u_max = F H^2 / (8 nu) fixed.
double force_driven_error(CollisionParams p, int H, double umax) {
  Lattice lat({1, H, 1});
  const Flag wall = lat.add_boundary({"plates", BoundaryKind::no_slip});
  lat.set_face(Face::y_min, wall);
  lat.set_face(Face::y_max, wall);
  const double nu = (p.tau - 0.5) / 3.0;
  const double F = 8.0 * nu * umax / (double(H) * H);
  Solver s(lat, p, {F, 0, 0});
  run_to_steady(s, 1e-13, 200, 400000);
  const auto m = lattice_moments(lat, s.body_force());
  std::vector<double> ref(static_cast<std::size_t>(H));
  for (int j = 0; j < H; ++j) ref[std::size_t(j)] = F / (2.0 * nu) * (j + 0.5) * (H - 0.5 - j);
  return rel_l2(m.ux, ref);
}

// Pressure-driven: lattice L x H x 1, L = 2H, rho_in/out = 1 +- drho/2 at the x faces.
// The analytic profile uses the mean density and the gradient (p_in - p_out)/L, and is
// compared with the profile at the two middle columns.
double pressure_driven_error(CollisionParams p, int H, double umax,
                             BoundaryKind kind = BoundaryKind::pressure) {
  const int L = 2 * H;
  Lattice lat({L, H, 1});
  const Flag wall = lat.add_boundary({"plates", BoundaryKind::no_slip});
  const double nu = (p.tau - 0.5) / 3.0;
  const double grad = 8.0 * nu * umax / (double(H) * H);  // = dp/dx
  const double drho = grad * L / cs2;
  const Flag in = lat.add_boundary({"inlet", kind, 1.0 + 0.5 * drho});
  const Flag out = lat.add_boundary({"outlet", kind, 1.0 - 0.5 * drho});
  lat.set_face(Face::x_min, in);
  lat.set_face(Face::x_max, out);
  lat.set_face(Face::y_min, wall);
  lat.set_face(Face::y_max, wall);
  Solver s(lat, p);
  run_to_steady(s, 1e-8, 200, 400000);
  const auto m = lattice_moments(lat, {0, 0, 0});
  std::vector<double> num(static_cast<std::size_t>(H)), ref(static_cast<std::size_t>(H));
  for (int j = 0; j < H; ++j) {
    const std::size_t a = std::size_t(L / 2 - 1 + L * j), b = a + 1;
    num[std::size_t(j)] = 0.5 * (m.ux[a] + m.ux[b]);
    // Mass flux is constant along x: compare rho u with the incompressible flux.
    num[std::size_t(j)] *= 0.5 * (m.rho[a] + m.rho[b]);
    ref[std::size_t(j)] = grad / (2.0 * nu) * (j + 0.5) * (H - 0.5 - j);
  }
  return rel_l2(num, ref);
}

}  // namespace

TEST_CASE("Poiseuille, body force, BGK: second order" * doctest::test_suite("physics")) {
  const CollisionParams p{CollisionKind::bgk, 0.9};
  const double e8 = force_driven_error(p, 8, 0.02), e16 = force_driven_error(p, 16, 0.02),
               e32 = force_driven_error(p, 32, 0.02);
  const double o1 = std::log2(e8 / e16), o2 = std::log2(e16 / e32);
  std::printf("Poiseuille force BGK tau=0.9: L2 rel error H=8 %.3e, 16 %.3e, 32 %.3e; order %.2f %.2f\n",
              e8, e16, e32, o1, o2);
  CHECK(e32 < 2e-3);
  CHECK(o1 == doctest::Approx(2.0).epsilon(0.1));
  CHECK(o2 == doctest::Approx(2.0).epsilon(0.1));
}

TEST_CASE("Poiseuille, body force, TRT Lambda = 3/16: exact to machine precision") {
  for (double tau : {0.6, 0.9, 1.7}) {
    const CollisionParams p{CollisionKind::trt, tau, 3.0 / 16.0};
    const double e8 = force_driven_error(p, 8, 0.02), e16 = force_driven_error(p, 16, 0.02);
    std::printf("Poiseuille force TRT 3/16 tau=%.2f: L2 rel error H=8 %.3e, H=16 %.3e\n", tau, e8,
                e16);
    CHECK(e8 < 1e-11);
    CHECK(e16 < 1e-11);
  }
}

TEST_CASE("Poiseuille, body force, regularized: second order" * doctest::test_suite("physics")) {
  const CollisionParams p{CollisionKind::regularized, 0.9};
  const double e8 = force_driven_error(p, 8, 0.02), e16 = force_driven_error(p, 16, 0.02),
               e32 = force_driven_error(p, 32, 0.02);
  const double o1 = std::log2(e8 / e16), o2 = std::log2(e16 / e32);
  std::printf("Poiseuille force regularized tau=0.9: H=8 %.3e, 16 %.3e, 32 %.3e; order %.2f %.2f\n",
              e8, e16, e32, o1, o2);
  CHECK(e32 < 2e-3);
  CHECK(o2 > 1.8);
}

TEST_CASE("Poiseuille, pressure difference, BGK and TRT" * doctest::test_suite("physics")) {
  const CollisionParams bgk{CollisionKind::bgk, 0.9};
  const double e8 = pressure_driven_error(bgk, 8, 1e-3), e16 = pressure_driven_error(bgk, 16, 1e-3),
               e32 = pressure_driven_error(bgk, 32, 1e-3);
  const double o1 = std::log2(e8 / e16), o2 = std::log2(e16 / e32);
  std::printf("Poiseuille pressure BGK tau=0.9: H=8 %.3e, 16 %.3e, 32 %.3e; order %.2f %.2f\n", e8,
              e16, e32, o1, o2);
  CHECK(e32 < 3e-3);
  CHECK(o2 > 1.7);
  const CollisionParams trt{CollisionKind::trt, 0.9, 3.0 / 16.0};
  const double t8 = pressure_driven_error(trt, 8, 1e-3), t16 = pressure_driven_error(trt, 16, 1e-3);
  std::printf("Poiseuille pressure TRT 3/16 tau=0.9: H=8 %.3e, 16 %.3e\n", t8, t16);
  // TRT 3/16 is exact in the bulk; what is left comes from the pressure boundary (its
  // regularized non-equilibrium drops the part TRT keeps) and converges: 7.4e-5, 9.3e-6.
  CHECK(t8 < 2e-4);
  CHECK(t16 < 3e-5);
  CHECK(std::log2(t8 / t16) > 1.8);
}

TEST_CASE("Poiseuille, pressure difference: plain anti-bounce-back has a viscous error") {
  // Documents why BoundaryKind::pressure is not plain anti-bounce-back: the error does not
  // decrease with resolution (the shear stress is missing on the diagonal links).
  const CollisionParams trt{CollisionKind::trt, 0.9, 3.0 / 16.0};
  const double a8 = pressure_driven_error(trt, 8, 1e-3, BoundaryKind::pressure_abb);
  const double a16 = pressure_driven_error(trt, 16, 1e-3, BoundaryKind::pressure_abb);
  std::printf("Poiseuille pressure_abb TRT 3/16 tau=0.9: H=8 %.3e, 16 %.3e\n", a8, a16);
  CHECK(a8 > 0.02);
  CHECK(a16 > 0.02);
}
