// Lattice geometry, boundary links, checkpoints, thread independence, watchdog, fields,
// moving walls, velocity inlet, and a Hele-Shaw cell with a cylindrical inlet at constant
// pressure and an open perimeter at p = 0.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <unistd.h>
#include <limits>
#include <vector>

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "lbm/fields.hpp"
#include "lbm/solver.hpp"
#include "lbm/stream_collide.hpp"

using namespace softsand;
using namespace softsand::lbm;

TEST_CASE("uniform rest state stays at rest in a periodic box") {
  Lattice lat({6, 5, 4});
  Solver s(lat, {CollisionKind::bgk, 0.8});
  s.run(10);
  const auto m = lattice_moments(lat, {0, 0, 0});
  for (std::size_t c = 0; c < m.rho.size(); ++c) {
    CHECK(m.rho[c] == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(std::abs(m.ux[c]) < 1e-15);
  }
}

namespace {

// A busy little scene: walls, a solid block, a pressure inlet and outlet, a moving lid,
// a body force, a perturbed initial state.
void build_scene(Lattice& lat) {
  const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.002});
  const Flag out = lat.add_boundary({"outlet", BoundaryKind::pressure, 0.999});
  const Flag lid = lat.add_boundary({"lid", BoundaryKind::moving_wall, 1.0, {0.02, 0, 0.01}});
  lat.set_face(Face::x_min, in);
  lat.set_face(Face::x_max, out);
  lat.set_face(Face::y_min, solid_flag);
  lat.set_face(Face::y_max, lid);
  lat.mark(solid_flag, [](int i, int j, int k) { return i > 8 && i < 12 && j < 6 && k > 2; });
  lat.set_equilibrium([](int i, int j, int k) { return 1.0 + 1e-3 * std::sin(i + 2 * j + 3 * k); },
                      [](int i, int j, int k) {
                        return std::array<double, 3>{0.01 * std::cos(j), 0.005 * std::sin(i * k), 0};
                      });
}

std::vector<double> run_scene(CollisionKind kind, int threads, int steps) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  Lattice lat({23, 17, 9});
  build_scene(lat);
  Solver s(lat, {kind, 0.7}, {1e-6, 0, 2e-6});
  s.run(steps);
  return lat.save_populations();
}

}  // namespace

namespace {

// An independent reference for the in-place kernels: plain two-array pull streaming and
// BGK collision on a periodic box, written from the textbook update, not from lbm/'s code.
// f[q][c] holds the post-collision populations f*_q of interior cell c = i + N (j + N k).
std::vector<std::vector<double>> reference_bgk_steps(std::vector<std::vector<double>> f, int N, double tau,
                                                     int steps) {
  const auto cell = [N](int i, int j, int k) {
    const auto wrap = [N](int a) { return (a % N + N) % N; };
    return std::size_t(wrap(i) + N * (wrap(j) + N * wrap(k)));
  };
  std::vector<std::vector<double>> in(Q, std::vector<double>(f[0].size()));
  for (int s = 0; s < steps; ++s) {
    for (int q = 0; q < Q; ++q)  // stream: f_q(x) = f*_q(x - c_q)
      for (int k = 0; k < N; ++k)
        for (int j = 0; j < N; ++j)
          for (int i = 0; i < N; ++i) in[q][cell(i, j, k)] = f[q][cell(i - cx[q], j - cy[q], k - cz[q])];
    for (std::size_t c = 0; c < in[0].size(); ++c) {  // collide: f* = f - (f - f_eq) / tau
      double rho = 0, jx = 0, jy = 0, jz = 0;
      for (int q = 0; q < Q; ++q) rho += in[q][c], jx += cx[q] * in[q][c], jy += cy[q] * in[q][c], jz += cz[q] * in[q][c];
      const double ux = jx / rho, uy = jy / rho, uz = jz / rho, uu = ux * ux + uy * uy + uz * uz;
      for (int q = 0; q < Q; ++q) {
        const double cu = cx[q] * ux + cy[q] * uy + cz[q] * uz;
        const double feq = w[q] * rho * (1 + 3 * cu + 4.5 * cu * cu - 1.5 * uu);
        f[q][c] = in[q][c] - (in[q][c] - feq) / tau;
      }
    }
  }
  return f;
}

}  // namespace

TEST_CASE("the in-place kernel matches a plain two-array stream-then-collide (BGK, periodic)") {
  const int N = 11;  // odd and not a multiple of 8: rows with padding, wrap-around on every face
  const double tau = 0.8;
  Lattice lat({N, N, N});
  lat.set_equilibrium([&](int i, int, int k) { return 1.0 + 0.01 * std::sin(2 * M_PI * (i + 2 * k) / N); },
                      [&](int i, int j, int k) {
                        return std::array<double, 3>{0.03 * std::sin(2 * M_PI * j / N), -0.02 * std::cos(2 * M_PI * k / N),
                                                     0.025 * std::sin(2 * M_PI * (i + j) / N)};
                      });
  std::vector<std::vector<double>> f(Q, std::vector<double>(std::size_t(N) * N * N));
  auto read = [&](std::vector<std::vector<double>>& out) {
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i)
          for (int q = 0; q < Q; ++q)
            out[q][std::size_t(i + N * (j + N * k))] = lat.population(q, lat.index(i, j, k));
  };
  read(f);
  const int steps = 13;  // odd: ends in the other parity of the AA pattern than it started
  const auto ref = reference_bgk_steps(f, N, tau, steps);
  Solver s(lat, {CollisionKind::bgk, tau});
  for (int n = 0; n < steps; ++n) s.step();
  read(f);
  double diff = 0, moved = 0;
  for (int q = 0; q < Q; ++q)
    for (std::size_t c = 0; c < f[q].size(); ++c) {
      diff = std::max(diff, std::abs(f[q][c] - ref[q][c]));
      moved = std::max(moved, std::abs(ref[q][c] - f[q][(c + 1) % f[q].size()]));
    }
  INFO("largest difference ", diff);
  CHECK(diff <= 1e-14);   // round-off of a different summation order only
  CHECK(moved > 1e-4);    // the comparison is sensitive: neighbouring cells differ by far more
}

TEST_CASE("results are bitwise identical on 1 and 2 threads") {
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    const auto a = run_scene(kind, 1, 30), b = run_scene(kind, 2, 30);
    REQUIRE(a.size() == b.size());
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  }
}

TEST_CASE("in place: the two parities of the AA pattern give the same bits") {
  // The same scene started in the local and in the shifted state (the latter after one
  // step from a restored copy of the initial state): after the same number of steps the
  // post-collision populations agree bit for bit, so neither kernel nor the boundary and
  // periodic passes depend on the parity.
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    Lattice a({23, 17, 9}), b({23, 17, 9});
    build_scene(a);
    build_scene(b);
    Solver sa(a, {kind, 0.7}, {1e-6, 0, 2e-6}), sb(b, {kind, 0.7}, {1e-6, 0, 2e-6});
    sa.run(1);
    sb.run(1);
    b.load_populations(b.save_populations());  // b: back to the local layout, a stays shifted
    REQUIRE(a.shifted() != b.shifted());
    sa.run(11);
    sb.run(11);
    const auto pa = a.save_populations(), pb = b.save_populations();
    CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)) == 0);
  }
}

namespace {
// The shape of a collision decorator (what the partially saturated cells of coupling/
// will be): per-cell data indexed by Cell::n, the wrapped operator called per cell.
// With blend = 0 everywhere it must reproduce the wrapped operator exactly.
template <class Base>
struct BlendWithRest {
  Base base;
  const double* blend;  // per padded cell, in [0, 1]
  template <bool Forced>
  [[gnu::always_inline]] void collide(Cell& c) const {
    base.template collide<Forced>(c);
    const double b = blend[c.n];
    double rest[Q];
    equilibrium(c.rho, 0.0, 0.0, 0.0, rest);
    for (int i = 0; i < Q; ++i) c.f[i] = (1.0 - b) * c.f[i] + b * rest[i];
  }
};
}  // namespace

TEST_CASE("a collision decorator with per-cell data plugs into lbm::step") {
  Lattice a({23, 17, 9}), b({23, 17, 9});
  build_scene(a);
  build_scene(b);
  std::vector<double> zero(std::size_t(b.padded_cells()), 0.0);
  const Trt trt(0.7, 3.0 / 16.0);
  const BlendWithRest<Trt> wrapped{trt, zero.data()};
  const UniformForce force{1e-6, 0, 2e-6};
  for (int s = 0; s < 10; ++s) {
    step(a, trt, force);
    step(b, wrapped, force);
  }
  const auto pa = a.save_populations(), pb = b.save_populations();
  CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)) == 0);
  // A full blend to rest stops the flow in one step.
  std::vector<double> one(std::size_t(b.padded_cells()), 1.0);
  step(b, BlendWithRest<Trt>{trt, one.data()}, NoForce{});
  const auto m = lattice_moments(b, {0, 0, 0});
  for (std::size_t c = 0; c < m.ux.size(); c += 97)
    if (b.flag_at(b.index(int(c % 23), int((c / 23) % 17), int(c / (23 * 17)))) == fluid_flag)
      CHECK(std::abs(m.ux[c]) < 1e-15);
}

TEST_CASE("a restored checkpoint continues bitwise identically") {
  Lattice lat({23, 17, 9});
  build_scene(lat);
  Solver s(lat, {CollisionKind::trt, 0.7}, {1e-6, 0, 2e-6});
  s.run(21);
  const auto saved = lat.save_populations();
  s.run(25);
  const auto direct = lat.save_populations();

  Lattice lat2({23, 17, 9});
  build_scene(lat2);
  lat2.load_populations(saved);
  Solver s2(lat2, {CollisionKind::trt, 0.7}, {1e-6, 0, 2e-6});
  s2.set_steps_done(21);
  s2.run(25);
  const auto restarted = lat2.save_populations();
  REQUIRE(direct.size() == restarted.size());
  CHECK(std::memcmp(direct.data(), restarted.data(), direct.size() * sizeof(double)) == 0);
  CHECK(s2.steps_done() == 46);
  CHECK_THROWS_AS(lat2.load_populations(std::vector<double>(10)), InputError);
}

TEST_CASE("a checkpoint writes and reads the populations in slabs, with the bits of the whole array") {
  // Large enough to be deferred on loading (more than Checkpoint::deferred_values), and
  // slabs that cross from one direction's array into the next.
  const LatticeSize size{64, 60, 60};
  Lattice lat(size);
  lat.set_equilibrium([](int i, int j, int k) { return 1.0 + 1e-3 * std::sin(0.3 * i + 0.2 * j - 0.1 * k); },
                      [](int i, int j, int k) {
                        return std::array<double, 3>{0.01 * std::cos(0.1 * j), 0.02 * std::sin(0.2 * k), 1e-3 * i};
                      });
  Solver s(lat, {CollisionKind::trt, 0.7});
  s.run(3);  // a shifted state: the slots are not the plain layout
  REQUIRE(lat.population_values() > Checkpoint::deferred_values);
  REQUIRE(lat.population_values() % Checkpoint::slab_values != 0);
  const auto whole = lat.save_populations();

  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("softsand_test_slabs_" + std::to_string(::getpid()) + ".h5");
  Checkpoint cp;
  cp.put_source("lattice/populations", lat.population_values(),
                [&](std::size_t begin, std::span<double> out) { lat.save_populations(begin, out); });
  cp.put_scalar("small", 2.5);
  cp.save(file);
  CHECK(cp.reals("lattice/populations") == whole);  // a source read whole: the same values

  const Checkpoint back = Checkpoint::load(file);
  CHECK(back.real_size("lattice/populations") == whole.size());
  Lattice lat2(size);
  back.read_reals("lattice/populations",
                  [&](std::size_t begin, std::span<const double> v) { lat2.load_populations(begin, v); });
  const auto restored = lat2.save_populations();
  REQUIRE(restored.size() == whole.size());
  CHECK(std::memcmp(restored.data(), whole.data(), whole.size() * sizeof(double)) == 0);
  CHECK(back.scalar("small") == 2.5);
  CHECK(back == cp);  // the deferred array read whole, compared with the source's values

  // A deferred array is read from the file when asked for: a file changed since is refused.
  const Checkpoint again = Checkpoint::load(file);
  {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    REQUIRE(f);
    std::fputs("not an HDF5 file any more", f);
    std::fclose(f);
  }
  CHECK_THROWS_AS(again.reals("lattice/populations"), InputError);
  std::filesystem::remove(file);
  std::vector<double> ten(10);
  CHECK_THROWS_AS(lat2.save_populations(whole.size() - 5, ten), InputError);  // past the end
}

TEST_CASE("Couette flow between a fixed and a moving wall is linear (exact)") {
  const int H = 10;
  Lattice lat({1, H, 1});
  const double uw = 0.03;
  const Flag lid = lat.add_boundary({"lid", BoundaryKind::moving_wall, 1.0, {uw, 0, 0}});
  lat.set_face(Face::y_min, solid_flag);
  lat.set_face(Face::y_max, lid);
  for (auto kind : {CollisionKind::bgk, CollisionKind::trt, CollisionKind::regularized}) {
    lat.set_equilibrium(1.0, {0, 0, 0});
    Solver s(lat, {kind, 0.9});
    s.run(6000);
    const auto m = lattice_moments(lat, {0, 0, 0});
    for (int j = 0; j < H; ++j)
      CHECK(m.ux[std::size_t(j)] == doctest::Approx(uw * (j + 0.5) / H).epsilon(1e-9));
  }
}

TEST_CASE("velocity inlet: the imposed flux goes through the channel") {
  // Plug inflow u_in at x = -1/2 (moving-wall links), pressure outlet at x = L - 1/2,
  // plates at y. The steady flux through every cross-section is u_in H (rho ~ 1).
  const int L = 24, H = 8;
  Lattice lat({L, H, 1});
  const double uin = 0.01;
  const Flag in = lat.add_boundary({"inflow", BoundaryKind::moving_wall, 1.0, {uin, 0, 0}});
  const Flag out = lat.add_boundary({"outlet", BoundaryKind::pressure, 1.0});
  lat.set_face(Face::x_min, in);
  lat.set_face(Face::x_max, out);
  lat.set_face(Face::y_min, solid_flag);
  lat.set_face(Face::y_max, solid_flag);
  Solver s(lat, {CollisionKind::trt, 0.8});
  s.run(8000);
  const auto m = lattice_moments(lat, {0, 0, 0});
  for (int i : {2, L / 2, L - 3}) {
    double flux = 0;
    for (int j = 0; j < H; ++j) flux += m.rho[std::size_t(i + L * j)] * m.ux[std::size_t(i + L * j)];
    CHECK(flux == doctest::Approx(uin * H).epsilon(0.02));
  }
}

TEST_CASE("watchdog: a non-finite cell is caught with its coordinates, fields refuse NaN") {
  Lattice lat({8, 6, 4});
  Solver s(lat, {CollisionKind::trt, 0.8}, {0, 0, 0}, {5, 0.5, 0.4});
  s.run(3);
  lat.set_population(3, lat.index(5, 2, 1), std::numeric_limits<double>::quiet_NaN());
  const auto rep = s.scan();
  CHECK_FALSE(rep.ok);
  CHECK(rep.i == 5);
  CHECK(rep.j == 2);
  CHECK(rep.k == 1);
  CHECK(rep.message.find("cell (5, 2, 1)") != std::string::npos);
  CHECK_THROWS_AS(s.check(), InstabilityError);
  CHECK_THROWS_AS(fluid_fields(lat, LbmUnits::from_tau(1e-4, 0.8, 1e-6, 1000), {0, 0, 0}),
                  InstabilityError);
  // Within one interval of the watchdog, run() throws.
  CHECK_THROWS_AS(s.run(5), InstabilityError);
}

TEST_CASE("fields in SI units") {
  Lattice lat({4, 3, 2});
  const LbmUnits u = LbmUnits::from_dt(1e-4, 1e-5, 1e-6, 1000);  // c = dx/dt = 10 m/s
  lat.set_equilibrium(1.003, {0.01, -0.02, 0.0});
  lat.set_flag(0, 0, 0, solid_flag);
  lat.finalize();
  const auto f = fluid_fields(lat, u, {0, 0, 0});
  CHECK(f.pressure.size() == 24);
  CHECK(f.velocity.size() == 72);
  CHECK(f.flag[0] == solid_flag);
  CHECK(f.velocity[0] == 0.0);
  CHECK(f.pressure[1] == doctest::Approx(0.003 / 3.0 * 1000 * 100));  // Pa
  CHECK(f.velocity[3] == doctest::Approx(0.1));                       // m/s
  CHECK(f.velocity[4] == doctest::Approx(-0.2));
  CHECK(f.density[1] == doctest::Approx(1003.0));
}

namespace {

struct HeleShaw {
  double error = 0;     // max |p - p_log| / p_in on the mid-plane, r0 + 2 < r < R - 2
  bool caught = false;  // the watchdog stopped the run
};

// Hele-Shaw cell: plates at z (gap 4 cells), inlet disk r < r0 = 4 at rho_in, everything
// beyond R = 21 at rho = 1 (p = 0). The exact Stokes solution is parabolic across the gap
// with the logarithmic pressure p(r) = p_in ln(R/r) / ln(R/r0).
HeleShaw hele_shaw(BoundaryKind kind, bool extrapolate, CollisionKind op, double tau,
                   double drho, int steps) {
  const int N = 48, gap = 4;
  const double c = 0.5 * (N - 1), r0 = 4.0, R = 21.0;
  Lattice lat({N, N, gap});
  const Flag inlet = lat.add_boundary({"inlet", kind, 1.0 + drho, {0, 0, 0}, extrapolate});
  const Flag outer = lat.add_boundary({"outer perimeter", kind, 1.0, {0, 0, 0}, extrapolate});
  lat.set_face(Face::z_min, solid_flag);
  lat.set_face(Face::z_max, solid_flag);
  lat.mark(inlet, [&](int i, int j, int) { return std::hypot(i - c, j - c) < r0; });
  lat.mark(outer, [&](int i, int j, int) { return std::hypot(i - c, j - c) > R; });
  Solver s(lat, {op, tau, 3.0 / 16.0}, {0, 0, 0}, {100, 0.5, 0.4});
  HeleShaw out;
  try {
    s.run(steps);
  } catch (const InstabilityError&) {
    out.caught = true;
    return out;
  }
  const auto m = lattice_moments(lat, {0, 0, 0});
  for (int i = 0; i < N; ++i) {
    const int j = N / 2, k = gap / 2;
    const double r = std::hypot(i - c, j - c);
    if (r < r0 + 2 || r > R - 2) continue;
    const std::size_t n = std::size_t(i + N * (j + N * k));
    const double ref = drho * std::log(R / r) / std::log(R / r0);
    out.error = std::max(out.error, std::abs(m.rho[n] - 1.0 - ref) / drho);
    CHECK(m.ux[n] * (i - c) / r > 0);  // outward
  }
  return out;
}

}  // namespace

TEST_CASE("Hele-Shaw cell: cylindrical inlet at constant pressure, open perimeter at p = 0" * doctest::test_suite("physics")) {
  // r0/h = 1 at tau = 0.8. Measured: 3.6% (pressure, normal velocity extrapolated), 10.4%
  // (pressure, zero-gradient velocity), 4.9% (pressure_abb); at r0 = 8, h = 4 the
  // errors drop several-fold (2.8% and 0.5% for the zero-gradient and abb variants).
  const auto ex = hele_shaw(BoundaryKind::pressure, true, CollisionKind::trt, 0.8, 1e-3, 3000);
  const auto zg = hele_shaw(BoundaryKind::pressure, false, CollisionKind::trt, 0.8, 1e-3, 3000);
  const auto abb = hele_shaw(BoundaryKind::pressure_abb, false, CollisionKind::trt, 0.8, 1e-3, 3000);
  std::printf("Hele-Shaw radial r0/h = 1, tau 0.8: max |p - p_log| / p_in: pressure %.3f,"
              " pressure (zero-gradient u) %.3f, pressure_abb %.3f\n",
              ex.error, zg.error, abb.error);
  CHECK(ex.error < 0.05);
  CHECK(zg.error < 0.12);
  CHECK(abb.error < 0.06);
}

TEST_CASE("Hele-Shaw cell at tau = 0.51: which boundary variants stay stable" * doctest::test_suite("physics")) {
  // drho = 0.002, regularized bulk. Found: zero-gradient velocity bounded; the
  // extrapolated velocity and plain anti-bounce-back blow up at the staircase cells of
  // the outer perimeter (caught by the watchdog). TRT blows up with every variant.
  const auto zg = hele_shaw(BoundaryKind::pressure, false, CollisionKind::regularized, 0.51, 2e-3, 1500);
  const auto ex = hele_shaw(BoundaryKind::pressure, true, CollisionKind::regularized, 0.51, 2e-3, 1500);
  const auto trt = hele_shaw(BoundaryKind::pressure, false, CollisionKind::trt, 0.51, 2e-3, 1500);
  std::printf("Hele-Shaw tau 0.51 regularized: zero-gradient u %s, extrapolated u %s; TRT %s\n",
              zg.caught ? "caught" : "bounded", ex.caught ? "caught" : "bounded",
              trt.caught ? "caught" : "bounded");
  CHECK_FALSE(zg.caught);
  CHECK(ex.caught);
  CHECK(trt.caught);
}
