// The PSM kernel and the coupled system: equivalence with the plain operator at zero solid
// fraction, Galilean invariance, momentum balance, thread-count determinism, drag on a
// simple cubic array (coarse), checkpoint restart bitwise.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <tbb/global_control.h>

#include "apps/studies/verify_coupled.hpp"
#include "coupling_test_util.hpp"
#include "lbm/solver.hpp"

using namespace softsand;
using namespace softsand::coupling;
using namespace softsand::coupling::test;

namespace {
std::array<double, 3> fluid_momentum(const lbm::Lattice& lat) {
  std::array<double, 3> m{0, 0, 0};
  const auto& s = lat.size();
  const lbm::ConstSlots post = lat.post_collision();
  for (int k = 0; k < s.nz; ++k)
    for (int j = 0; j < s.ny; ++j)
      for (int i = 0; i < s.nx; ++i) {
        const Index n = lat.index(i, j, k);
        for (int q = 0; q < lbm::Q; ++q) {
          m[0] += lbm::cx[q] * post(q, n);
          m[1] += lbm::cy[q] * post(q, n);
          m[2] += lbm::cz[q] * post(q, n);
        }
      }
  return m;
}
}  // namespace

TEST_CASE("PSM without particles is the plain operator to round-off") {
  for (auto kind : {lbm::CollisionKind::bgk, lbm::CollisionKind::trt, lbm::CollisionKind::regularized}) {
    CouplingOptions opt;
    opt.body_force = {3e-2, 0, 1e-2};
    CoupledSystem sys = make_cube(12, {}, opt, kind, 0.7);
    auto u0 = [](int i, int j, int k) {
      return std::array<double, 3>{0.01 * std::sin(0.5 * j), 0.01 * std::cos(0.3 * k), 0.005 * std::sin(0.7 * i)};
    };
    sys.lattice().set_equilibrium([](int, int, int) { return 1.0; }, u0);
    lbm::Lattice ref({12, 12, 12});
    ref.set_equilibrium([](int, int, int) { return 1.0; }, u0);
    lbm::CollisionParams cp;
    cp.kind = kind;
    cp.tau = 0.7;
    const double g_lat = sys.units().force_density_to_lattice(3e-2), gz = sys.units().force_density_to_lattice(1e-2);
    lbm::Solver solver(ref, cp, {g_lat, 0, gz});
    for (int s = 0; s < 10; ++s) {
      sys.step();
      solver.step();
    }
    const auto a = sys.lattice().save_populations(), b = ref.save_populations();
    double diff = 0;
    for (std::size_t q = 0; q < a.size(); ++q) diff = std::max(diff, std::abs(a[q] - b[q]));
    // Not always bitwise: the compiler contracts a*b+c into FMAs differently in the two
    // instantiations (1e-17 seen); the PSM path itself is the base operator unchanged.
    INFO("operator ", std::string(lbm::to_string(kind)), " largest difference ", diff);
    CHECK(diff <= 1e-14);
  }
}

TEST_CASE("Galilean check: a sphere moving with the fluid feels no force") {
  const Vec3 U(0.01, -0.004, 0.002);  // m/s (lattice ~ 0.003)
  CoupledSystem sys = make_cube(20, {{Vec3(8.3, 7.9, 8.1), 3.2, U}}, {}, lbm::CollisionKind::trt, 0.8);
  const double ul = sys.units().velocity_to_lattice(1.0);
  sys.lattice().set_equilibrium(1.0, {U.x() * ul, U.y() * ul, U.z() * ul});
  const double scale = 6 * std::numbers::pi * test_rho * test_nu * 3.2 * test_dx * U.norm();  // Stokes drag at U
  double worst = 0;
  for (int s = 0; s < 40; ++s) {
    sys.step();
    worst = std::max(worst, sys.hydro_force()[0].norm() / scale);
  }
  const Vec3 moved = sys.dem().particles().x[0] / test_dx - Vec3(8.3, 7.9, 8.1);
  std::printf("Galilean: sphere moved %.3f cells, largest |F| / Stokes drag at U = %.2e\n", moved.norm(), worst);
  CHECK(moved.norm() > 0.1);  // it did move through the lattice (solid fractions updated)
  CHECK(worst < 1e-10);
}

TEST_CASE("a coupled step hands the fluid's forces to the DEM without a neighbour rebuild") {
  // Grains at rest in fluid at rest do not move: after the first step's build the DEM has
  // no reason to rebuild its lists. (Setting the forces through particles_mut() asked for a
  // rebuild every coupled step: a resort and a list build per step, most of the DEM's time
  // in heleshaw_paper.)
  CoupledSystem sys = make_cube(20, {{Vec3(5.2, 6.1, 7.3), 2.5}, {Vec3(13.4, 12.2, 11.7), 3.1}});
  sys.step();
  const Index after_first = sys.dem().rebuild_count();
  for (int s = 0; s < 30; ++s) sys.step();
  CHECK(sys.dem().rebuild_count() == after_first);
  CHECK(sys.dem().particles().ext_f.size() == 2);  // the forces did arrive
}

TEST_CASE("momentum balance: force on the particles = minus the momentum the fluid gains") {
  // Two overlapping (cemented) spheres and a third, moving and spinning in fluid at rest.
  std::vector<Sphere> sp = {{Vec3(6.2, 7.0, 8.0), 2.6, Vec3(0.02, 0, 0), Vec3(0, 0, 50)},
                            {Vec3(10.6, 7.3, 8.1), 2.4, Vec3(-0.01, 0.01, 0), Vec3(30, 0, 0)},
                            {Vec3(8.0, 12.5, 8.0), 2.0, Vec3(0, 0, 0.01)}};
  CouplingOptions opt;
  opt.freeze_particles = true;
  CoupledSystem sys = make_cube(16, sp, opt, lbm::CollisionKind::trt, 0.8);
  const auto eps = sys.map().cell_solid_fraction();  // before the first update: empty tables
  (void)eps;
  double worst = 0, fscale = 0;
  for (int s = 0; s < 20; ++s) {
    const auto m0 = fluid_momentum(sys.lattice());
    sys.step();
    const auto m1 = fluid_momentum(sys.lattice());
    const double k = test_rho * std::pow(test_dx, 4) / std::pow(sys.units().dt(), 2);
    Vec3 F = Vec3::Zero();
    for (const Vec3& f : sys.hydro_force()) F += f;
    const Vec3 gain = Vec3(m1[0] - m0[0], m1[1] - m0[1], m1[2] - m0[2]) * k;
    fscale = std::max(fscale, sys.hydro_force()[0].norm());
    worst = std::max(worst, (gain + F).norm());
    CHECK((sys.fluid_reaction() + F).norm() <= 1e-12 * fscale);
  }
  std::printf("momentum balance: |dP_fluid/dt + sum F| = %.2e N, |F_0| = %.2e N\n", worst, fscale);
  CHECK(worst <= 1e-9 * fscale);
  // overlapping grains: capped at 1
  for (double e : sys.solid_fraction()) CHECK(e <= 1.0);
}

TEST_CASE("coupled forces are the same bits for 1 and 2 threads") {
  auto run = [](int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    std::vector<Sphere> sp = {{Vec3(5.2, 6.0, 8.0), 2.6, Vec3(0.02, 0, 0), Vec3(0, 0, 50)},
                              {Vec3(11.6, 10.3, 8.1), 2.4, Vec3(-0.01, 0.01, 0)}};
    CoupledSystem sys = make_cube(20, sp, {}, lbm::CollisionKind::trt, 0.8);
    sys.run(20);
    return std::make_pair(sys.hydro_force(), sys.lattice().save_populations());
  };
  const auto a = run(1), b = run(2);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
}

TEST_CASE("drag on a simple cubic array - c = 0.125 - 8 and 12 cells per diameter - against Zick & Homsy" * doctest::test_suite("physics")) {
  // PSM (Noble-Torczynski, TRT, tau = 1) under-predicts the drag at coarse resolution and
  // converges about second order (measured: -13.6% at d = 8, -6.9% at 12, -3.6% at 16 cells
  // per diameter; verify_coupled_run drag). The bounds below are those figures plus margin.
  double err[2];
  int n = 0;
  for (double d : {8.0, 12.0}) {
    DragCase c;
    c.cells_per_diameter = d;
    c.solid_fraction = 0.125;
    const DragResult r = drag_simple_cubic(c);
    std::printf("drag SC c=0.125 d=%g: K = %.3f, K_ZH = %.3f, error %.2f%%, Re %.1e, %d steps, %.2f s\n", d, r.K,
                r.K_ref, 100 * r.error, r.reynolds, r.steps, r.seconds);
    CHECK(r.converged);
    CHECK(r.reynolds < 0.05);
    err[n++] = r.error;
  }
  CHECK(std::abs(err[0]) < 0.16);
  CHECK(std::abs(err[1]) < 0.085);
  CHECK(std::abs(err[1]) < 0.7 * std::abs(err[0]));  // converges with resolution
}

TEST_CASE("checkpoint restart continues bitwise identically") {
  // Three spheres sinking under gravity in a periodic box, with contacts.
  std::vector<Sphere> sp = {{Vec3(8.0, 8.0, 9.95), 2.5, Vec3(0, 0, -0.01)},
                            {Vec3(8.5, 8.2, 5.0), 2.5},
                            {Vec3(12.0, 4.0, 8.0), 2.0, Vec3(0.01, 0, 0), Vec3(0, 20, 0)}};
  CoupledSystem a = make_cube(20, sp, {}, lbm::CollisionKind::trt, 0.8, true);
  a.run(15);
  Checkpoint cp;
  a.save(cp);
  const auto path = std::filesystem::temp_directory_path() / "softsand_coupling_restart.h5";
  cp.save(path);
  a.run(15);

  CoupledSystem b = make_cube(20, sp, {}, lbm::CollisionKind::trt, 0.8, true);
  b.restore(Checkpoint::load(path));
  std::filesystem::remove(path);
  b.run(15);
  CHECK(a.steps_done() == b.steps_done());
  CHECK(a.lattice().save_populations() == b.lattice().save_populations());
  CHECK(a.hydro_force() == b.hydro_force());
  CHECK(a.dem().particles().x == b.dem().particles().x);
  CHECK(a.dem().particles().v == b.dem().particles().v);
  CHECK(a.dem().particles().omega == b.dem().particles().omega);
  CHECK(a.solid_fraction() == b.solid_fraction());
}

TEST_CASE("coupled report names both time steps and the resolution - frozen particles stay put") {
  CouplingOptions opt;
  opt.freeze_particles = true;
  CoupledSystem sys = make_cube(20, {{Vec3(10, 10, 10), 2.5, Vec3(0.01, 0, 0)}}, opt);
  const std::string t = sys.report();
  INFO(t);
  CHECK(t.find("LBM dt") != std::string::npos);
  CHECK(t.find("DEM dt") != std::string::npos);
  CHECK(t.find("ratio") != std::string::npos);
  CHECK(t.find("cells per mean diameter") != std::string::npos);
  CHECK(t.find("warning: fewer than 6 cells") != std::string::npos);  // d = 5 cells
  CHECK(t.find("no lubrication") != std::string::npos);
  CHECK(sys.subcycling().substeps >= 1);
  CHECK(sys.dem().settings().dt == doctest::Approx(sys.units().dt() / sys.subcycling().substeps));
  const Vec3 x0 = sys.dem().particles().x[0];
  sys.run(5);
  CHECK(sys.dem().particles().x[0] == x0);
  CHECK(sys.hydro_force()[0].x() < 0);  // moving sphere in fluid at rest: drag opposes v
}

TEST_CASE("a density drift at rest is reported as one, with the grains that cover the cell") {
  // A grain of radius 3 cells in a periodic 20^3 box; after one step a cell's density is set
  // 0.55 off while the fluid stays at rest: the watchdog must not blame the resolution, and
  // the coupled report names what covers the cell.
  const auto drifted = [](int i, int j, int k) {
    CoupledSystem sys = make_cube(20, {{Vec3(10.0, 10.0, 10.0), 3.0}});
    sys.step();
    sys.lattice().set_equilibrium([&](int a, int b, int c) { return a == i && b == j && c == k ? 0.45 : 1.0; },
                                  [](int, int, int) { return std::array<double, 3>{0, 0, 0}; });
    std::string msg;
    try {
      sys.check_fluid();
    } catch (const lbm::WatchdogError& e) {
      msg = e.what();
      CHECK(e.report().i == i);
      CHECK(e.report().j == j);
      CHECK(e.report().k == k);
    }
    return msg;
  };
  const std::string inside = drifted(10, 10, 10), open = drifted(0, 0, 0);
  INFO(inside);
  INFO(open);
  CHECK(inside.find("nearly at rest") != std::string::npos);
  CHECK(inside.find("Reynolds") == std::string::npos);
  CHECK(inside.find("is covered by 1 grain (solid fraction 1)") != std::string::npos);
  CHECK(inside.find("borders no boundary") != std::string::npos);
  CHECK(open.find("nearly at rest") != std::string::npos);
  CHECK(open.find("is open fluid") != std::string::npos);
}
