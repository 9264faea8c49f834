// Single-precision storage (fluid.precision: single, lbm/lattice.hpp): thread independence,
// parities and restart bit for bit, the drift from double on small cases (a Poiseuille
// profile, a busy scene), mass conservation, the boundary mass balance, the memory.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "lbm/fields.hpp"
#include "lbm/flux.hpp"
#include "lbm/solver.hpp"
#include "lbm/stream_collide.hpp"

using namespace softsand;
using namespace softsand::lbm;

namespace {

constexpr LatticeOptions single_options{0, Precision::single_precision};

// The busy scene of test_lattice.cpp: pressure inlet and outlet, a wall, a moving lid, a
// solid block, a body force, a perturbed initial state.
void build_scene(Lattice& lat) {
  const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.002});
  const Flag out = lat.add_boundary({"outlet", BoundaryKind::pressure, 0.999});
  const Flag lid = lat.add_boundary({"lid", BoundaryKind::moving_wall, 1.0, {0.02, 0, 0.01}});
  const Flag abb = lat.add_boundary({"abb", BoundaryKind::pressure_abb, 1.0005});
  lat.set_face(Face::x_min, in);
  lat.set_face(Face::x_max, out);
  lat.set_face(Face::y_min, solid_flag);
  lat.set_face(Face::y_max, lid);
  lat.mark(solid_flag, [](int i, int j, int k) { return i > 8 && i < 12 && j < 6 && k > 2; });
  lat.mark(abb, [](int i, int j, int k) { return i == 16 && j > 10 && k == 4; });
  lat.set_equilibrium([](int i, int j, int k) { return 1.0 + 1e-3 * std::sin(i + 2 * j + 3 * k); },
                      [](int i, int j, int k) {
                        return std::array<double, 3>{0.01 * std::cos(j), 0.005 * std::sin(i * k), 0};
                      });
}

std::vector<double> run_scene(Precision p, CollisionKind kind, int threads, int steps) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  Lattice lat({23, 17, 9}, {0, p});
  build_scene(lat);
  Solver s(lat, {kind, 0.7}, {1e-6, 0, 2e-6});
  s.run(steps);
  return lat.save_populations();
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("single precision: populations are stored as floats of f - w") {
  Lattice lat({5, 4, 3}, single_options);
  CHECK(lat.precision() == Precision::single_precision);
  lat.set_equilibrium(1.0, {0, 0, 0});
  const Index n = lat.index(2, 1, 1);
  for (int q = 0; q < Q; ++q) CHECK(lat.population(q, n) == w[q]);  // the rest state exactly
  lat.set_population(4, n, w[4] + 1e-9);
  // A float of f itself would hold w_4 + 1e-9 to ~2e-9; the deviation keeps it to 1e-16.
  CHECK(std::abs(lat.population(4, n) - (w[4] + 1e-9)) < 1e-16);
  CHECK(storage_bytes_per_cell(Precision::single_precision) * 2 == storage_bytes_per_cell(Precision::double_precision));
  CHECK_THROWS_AS(lat.post_collision<double>(), std::logic_error);  // the storage is typed
  CHECK_NOTHROW(lat.post_collision<float>());
}

TEST_CASE("single precision: the lattice needs about half the memory") {
  const LatticeSize size{128, 96, 40};
  const double d = double(memory_estimate(size)), s = double(memory_estimate(size, Precision::single_precision));
  CHECK(s < 0.52 * d);
  CHECK(s > 0.48 * d);
}

TEST_CASE("single precision: results are bitwise identical on 1 and 2 threads") {
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    const auto a = run_scene(Precision::single_precision, kind, 1, 30);
    const auto b = run_scene(Precision::single_precision, kind, 2, 30);
    CHECK(same_bits(a, b));
  }
}

TEST_CASE("single precision: the two parities of the AA pattern give the same bits") {
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    Lattice a({23, 17, 9}, single_options), b({23, 17, 9}, single_options);
    build_scene(a);
    build_scene(b);
    Solver sa(a, {kind, 0.7}, {1e-6, 0, 2e-6}), sb(b, {kind, 0.7}, {1e-6, 0, 2e-6});
    sa.run(1);
    sb.run(1);
    b.load_populations(b.save_populations());  // b: back to the local layout, a stays shifted
    REQUIRE(a.shifted() != b.shifted());
    sa.run(11);
    sb.run(11);
    CHECK(same_bits(a.save_populations(), b.save_populations()));
  }
}

TEST_CASE("single precision: a restored checkpoint continues bitwise identically") {
  Lattice lat({23, 17, 9}, single_options);
  build_scene(lat);
  Solver s(lat, {CollisionKind::trt, 0.7}, {1e-6, 0, 2e-6});
  s.run(21);
  const auto saved = lat.save_populations();
  s.run(25);
  const auto direct = lat.save_populations();
  // The checkpoint holds the stored deviations widened to double: each is a float.
  for (std::size_t v = 0; v < saved.size(); v += 101) CHECK(double(float(saved[v])) == saved[v]);

  Lattice lat2({23, 17, 9}, single_options);
  build_scene(lat2);
  lat2.load_populations(saved);
  Solver s2(lat2, {CollisionKind::trt, 0.7}, {1e-6, 0, 2e-6});
  s2.set_steps_done(21);
  s2.run(25);
  CHECK(same_bits(direct, lat2.save_populations()));
}

TEST_CASE("single precision stays within float round-off of double: the busy scene, every operator") {
  // 200 steps of the busy scene: velocities of order 1e-2, density deviations 1e-3. The
  // stored deviations carry 24 bits; what accumulates over the steps stays far below the
  // flow's own scale (bound: 1e-6 of the largest speed, measured 4e-8 relative).
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    Lattice d({23, 17, 9}), s({23, 17, 9}, single_options);
    build_scene(d);
    build_scene(s);
    Solver sd(d, {kind, 0.7}, {1e-6, 0, 2e-6}), ss(s, {kind, 0.7}, {1e-6, 0, 2e-6});
    sd.run(200);
    ss.run(200);
    const auto md = lattice_moments(d, {1e-6, 0, 2e-6}), ms = lattice_moments(s, {1e-6, 0, 2e-6});
    double umax = 0, du = 0, drho = 0;
    for (std::size_t c = 0; c < md.rho.size(); ++c) {
      umax = std::max(umax, std::hypot(md.ux[c], md.uy[c], md.uz[c]));
      du = std::max(du, std::hypot(md.ux[c] - ms.ux[c], md.uy[c] - ms.uy[c], md.uz[c] - ms.uz[c]));
      drho = std::max(drho, std::abs(md.rho[c] - ms.rho[c]));
    }
    std::printf("single vs double, busy scene, %s: |u| max %.3e, |du| max %.3e (%.2e relative), |drho| max %.3e\n",
                to_string(kind), umax, du, du / umax, drho);
    CHECK(umax > 1e-3);  // there is a flow to compare
    CHECK(du < 1e-6 * umax);
    CHECK(drho < 1e-8);
  }
}

TEST_CASE("single precision: a body-force Poiseuille profile within 2e-5 of double, mass conserved") {
  // A channel of H = 16 cells between bounce-back plates, driven by a body force to
  // u_max = 0.01 (5000 steps: steady to 1e-4). The profile of the single lattice matches
  // the double one to 2e-5 of u_max (measured 4.1e-6: the round-off of the stored
  // deviations, accumulated over the ~H^2/nu steps a perturbation lives), and the mass of
  // the closed box stays within 2e-9 (relative) of its start (measured 5.3e-10; double
  // 3e-13).
  const int H = 16;
  const double tau = 0.8, nu = (tau - 0.5) / 3.0, umax = 0.01;
  const double g = 8.0 * nu * umax / (H * H);
  std::vector<double> profile[2];
  double mass_drift[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    Lattice lat({4, H, 1}, {0, p ? Precision::single_precision : Precision::double_precision});
    lat.set_face(Face::y_min, solid_flag);
    lat.set_face(Face::y_max, solid_flag);
    Solver s(lat, {CollisionKind::trt, tau}, {g, 0, 0});
    lat.finalize();
    const double m0 = fluid_mass(lat);
    s.run(5000);
    mass_drift[p] = std::abs(fluid_mass(lat) - m0) / m0;
    const auto m = lattice_moments(lat, {g, 0, 0});
    for (int j = 0; j < H; ++j) profile[p].push_back(m.ux[std::size_t(4 * j + 1)]);
  }
  double diff = 0, err = 0;
  for (int j = 0; j < H; ++j) {
    diff = std::max(diff, std::abs(profile[0][std::size_t(j)] - profile[1][std::size_t(j)]));
    const double y = j + 0.5, exact = g / (2 * nu) * y * (H - y);
    err = std::max(err, std::abs(profile[1][std::size_t(j)] - exact));
  }
  std::printf("Poiseuille single vs double: |du| max %.3e (u_max %.3e), single against exact %.3e; mass drift "
              "double %.2e, single %.2e\n",
              diff, umax, err, mass_drift[0], mass_drift[1]);
  CHECK(diff < 2e-5 * umax);
  CHECK(err < 1e-4 * umax);  // TRT at Lambda = 3/16 is exact here: what is left is single's
  CHECK(mass_drift[1] < 2e-9);
}

TEST_CASE("single precision: the boundary inflow closes the mass balance to float round-off") {
  // The channel of test_flux.cpp (pressure inlet and outlet, plates, a solid block). The
  // flux records what was stored; the interior collision rounds each stored deviation, so
  // the balance closes to that round-off (mass ~ 800: double closes it to 1e-11).
  Lattice lat({24, 12, 3}, single_options);
  const double drho = 0.01;
  const Flag wall = lat.add_boundary({"plates", BoundaryKind::no_slip});
  const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.0 + 0.5 * drho});
  const Flag out = lat.add_boundary({"outlet", BoundaryKind::pressure, 1.0 - 0.5 * drho});
  lat.set_face(Face::x_min, in);
  lat.set_face(Face::x_max, out);
  lat.set_face(Face::y_min, wall);
  lat.set_face(Face::y_max, wall);
  lat.mark(solid_flag, [](int i, int j, int) { return i >= 10 && i < 13 && j >= 4 && j < 7; });
  Solver s(lat, {CollisionKind::trt, 0.8});
  lat.finalize();
  double m0 = fluid_mass(lat), worst = 0, moved = 0;
  for (int n = 0; n < 300; ++n) {
    s.run(1);
    const auto q = boundary_inflow(lat);
    const double m1 = fluid_mass(lat);
    const double sum = q[wall] + q[in] + q[out] + q[solid_flag];
    worst = std::max(worst, std::abs((m1 - m0) - sum));
    moved = std::max(moved, std::abs(sum));
    m0 = m1;
  }
  std::printf("single: mass balance closes to %.2e per step (largest inflow %.2e)\n", worst, moved);
  CHECK(moved > 1e-3);
  CHECK(worst < 1e-7);
}
