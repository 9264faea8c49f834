// The fused PSM pass (psm_collision.hpp): the vectorised kernel for cells with one and two
// entries, its in-kernel solid velocities and its per-block force sums give what the exact
// per-entry code gives for every cell, run serially with one force sum per particle.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <random>
#include <tbb/global_control.h>

#include "coupling/particle_map.hpp"
#include "coupling/psm_collision.hpp"
#include "lbm/collision.hpp"
#include "lbm/stream_collide.hpp"

using namespace softsand;
using namespace softsand::coupling;

namespace {

// nx x ny x nz cells (default 24 x 20 x 16), periodic in x and y, walls at z; `grains`
// overlapping grains of radius 1.5-3 cells (cells shared by two and by three or more),
// moving and spinning, in a sheared flow; the same bits every time it is built.
struct Scene {
  lbm::Lattice lat;
  dem::ParticleStore p;
  explicit Scene(int nx = 24, int ny = 20, int nz = 16, int grains = 40) : lat({nx, ny, nz}) {
    lat.set_face(lbm::Face::z_min, lbm::solid_flag);
    lat.set_face(lbm::Face::z_max, lbm::solid_flag);
    lat.set_equilibrium([](int, int, int k) { return 1.0 + 1e-3 * std::sin(0.4 * k); },
                        [](int i, int j, int k) {
                          return std::array<double, 3>{0.02 * std::sin(0.3 * k), 0.01 * std::cos(0.5 * i),
                                                       0.005 * std::sin(0.2 * j)};
                        });
    lat.finalize();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(0, nx), uy(0, ny), uz(2, nz - 2), ur(1.5, 3);
    std::normal_distribution<double> g(0, 0.01);
    for (int i = 0; i < grains; ++i) {
      p.add(i, 0, Vec3(ux(rng), uy(rng), uz(rng)), ur(rng), 2500);
      p.v.back() = Vec3(g(rng), g(rng), g(rng));
      p.omega.back() = Vec3(g(rng), g(rng), g(rng));
    }
  }
};

MapOptions options() {
  MapOptions o;
  o.dx = 1;
  return o;
}

}  // namespace

namespace {
// One fused pass against the exact per-entry code on every cell, for a base operator, a solid
// policy and a forcing (the dense kernel's closed form for Bgk and Trt, its whole-array form
// for Regularized).
template <class Op, class Solid, class Force>
void compare_with_exact(const Op& op, const Solid& solid, const Force& none, double tau) {

  Scene a;  // the fused pass
  ParticleMap map_a(a.lat, options());
  map_a.update(a.p, tau);
  map_a.set_solid_velocities(a.p, 1.0);
  const PsmTables ta = map_a.tables();
  lbm::apply_boundaries(a.lat, none);
  psm_stream_collide(a.lat, PsmDense<Op, Solid>{op, ta, solid}, Psm<Op, Solid>{op, ta, solid}, none,
                     map_a.force_partials());
  std::vector<Vec3> force, torque;
  map_a.sum_forces(1.0, force, torque);

  Scene b;  // the exact code for every cell, serial, one sum per particle
  ParticleMap map_b(b.lat, options());
  map_b.update(b.p, tau);
  map_b.set_solid_velocities(b.p, 1.0);
  const PsmTables tb = map_b.tables();
  std::vector<PsmPartials> partials(1);
  std::vector<std::int32_t> row(b.p.size() + 1, -1);
  {
    PsmForceSink sink(tb, partials[0], row);
    Psm<Op, Solid> exact{op, tb, solid};
    exact.sink = &sink;
    lbm::apply_boundaries(b.lat, none);
    const lbm::StepSlots<double> slots(b.lat);
    for (const lbm::Run& r : b.lat.runs()) {
      const lbm::StepSlots<double> k = slots.for_run(r);  // the run's bounced walls
      for (Index n = r.begin; n < r.end; ++n) {
        lbm::Cell c;
        exact.at = b.lat.coords(n);
        lbm::update_cell(k, n, exact, none, c);
        lbm::store_cell(k, n, c.f);
      }
    }
  }

  // the scene has cells of every kind
  int pairs = 0, more = 0, full = 0;
  for (const auto& v : map_a.kernel_view()) {
    pairs += v.particles.size() == 2;
    more += v.particles.size() > 2;
    double b = 0;
    for (const double bs : v.b) b += bs;
    full += b >= psm_interior_b;  // fully covered: SolidFullyCovered in both kernels
  }
  MESSAGE("cells with two entries ", pairs, ", with three or more ", more, ", fully covered ", full);
  CHECK(pairs > 20);
  CHECK(more > 0);
  CHECK(full > 0);

  // Populations: the same arithmetic, not always the same bits (FMA contraction differs
  // between the vectorised and the scalar loop).
  const auto fa = a.lat.save_populations(), fb = b.lat.save_populations();
  REQUIRE(fa.size() == fb.size());
  double worst = 0;
  for (std::size_t q = 0; q < fa.size(); ++q) worst = std::max(worst, std::abs(fa[q] - fb[q]));
  MESSAGE("largest population difference ", worst);
  CHECK(worst <= 1e-15);

  // Forces and torques: per particle, the exact code's entries summed in one row.
  std::vector<Vec3> fref(b.p.size(), Vec3::Zero()), tref(b.p.size(), Vec3::Zero());
  for (std::size_t j = 0; j < partials[0].particle.size(); ++j) {
    const auto& s = partials[0].sum[j];
    fref[std::size_t(partials[0].particle[j])] += Vec3(s[0], s[1], s[2]);
    tref[std::size_t(partials[0].particle[j])] += Vec3(s[3], s[4], s[5]);
  }
  double fmax = 0, fdiff = 0, tmax = 0, tdiff = 0;
  for (std::size_t i = 0; i < b.p.size(); ++i) {
    fmax = std::max(fmax, fref[i].norm());
    tmax = std::max(tmax, tref[i].norm());
    fdiff = std::max(fdiff, (force[i] - fref[i]).norm());
    tdiff = std::max(tdiff, (torque[i] - tref[i]).norm());
  }
  MESSAGE("largest force ", fmax, " difference ", fdiff, "; torque ", tmax, " difference ", tdiff);
  CHECK(fmax > 1e-6);
  CHECK(fdiff <= 1e-12 * fmax);
  CHECK(tdiff <= 1e-12 * tmax);
}
}  // namespace

TEST_CASE("fused PSM pass - one- and two-entry cells and the force sums match the exact per-entry code") {
  const double tau = 0.8;
  lbm::UniformForce g;
  g.x = 2e-6;
  g.z = -1e-6;
  SUBCASE("trt, nonequilibrium bounce-back, unforced") {
    compare_with_exact(lbm::Trt(tau, 3.0 / 16.0), SolidNebb{}, lbm::NoForce{}, tau);
  }
  SUBCASE("trt, nonequilibrium bounce-back, forced") { compare_with_exact(lbm::Trt(tau, 3.0 / 16.0), SolidNebb{}, g, tau); }
  SUBCASE("bgk, superposition, forced") {
    compare_with_exact(lbm::Bgk(tau), SolidSuperposition{1.0 - 1.0 / tau}, g, tau);
  }
  SUBCASE("trt, solid-equilibrium bounce-back, unforced") {
    compare_with_exact(lbm::Trt(tau, 0.25), SolidEquilibriumBounceBack{}, lbm::NoForce{}, tau);
  }
  SUBCASE("regularized (the whole-array form), forced") {
    compare_with_exact(lbm::Regularized(tau), SolidNebb{}, g, tau);
  }
}

TEST_CASE("fused PSM pass - the same bits for 1 and 2 threads over several blocks of runs") {
  const double tau = 0.8;
  const lbm::Trt op(tau, 3.0 / 16.0);
  const lbm::NoForce none;
  const auto run = [&](int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    Scene s(16, 48, 48, 400);  // 2,304 runs of 16 cells: 5 blocks of 512 runs
    ParticleMap map(s.lat, options());
    map.update(s.p, tau);
    map.set_solid_velocities(s.p, 1.0);
    std::vector<Vec3> force, torque;
    for (int step = 0; step < 3; ++step) {
      const PsmTables t = map.tables();
      lbm::apply_boundaries(s.lat, none);
      psm_stream_collide(s.lat, PsmDense<lbm::Trt>{op, t}, Psm<lbm::Trt>{op, t}, none, map.force_partials());
      s.lat.advance();
      map.sum_forces(1.0, force, torque);
    }
    int pairs = 0;
    for (const auto& v : map.kernel_view()) pairs += v.particles.size() == 2;
    return std::make_tuple(s.lat.save_populations(), force, torque, map.force_partials().size(), pairs);
  };
  const auto a = run(1), b = run(2);
  CHECK(std::get<3>(a) == 5);
  CHECK(std::get<4>(a) > 500);
  CHECK(std::get<0>(a) == std::get<0>(b));
  CHECK(std::get<1>(a) == std::get<1>(b));
  CHECK(std::get<2>(a) == std::get<2>(b));
}

TEST_SUITE_END();
