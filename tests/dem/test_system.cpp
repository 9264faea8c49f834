// Whole-system tests: energy, determinism, checkpoints, history, periodicity, losses.
#include "apps/studies/bench_dem.hpp"
#include "dem/dem_system.hpp"
#include "dem/insertion.hpp"
#include "dem/measure.hpp"
#include "core/rng.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <numbers>

using namespace softsand;
using namespace softsand::dem;

namespace {

// A gas of equal spheres in a periodic box with random velocities.
DemSystem gas(double e, double mu, double side, Index n, double dt, double speed, std::uint64_t seed = 7) {
  Domain d;
  d.lo = Vec3::Zero();
  d.hi = Vec3::Constant(side);
  d.periodic = {true, true, true};
  DemSettings st;
  st.dt = dt;
  DemSystem s(d, test::paper_material(e, mu), st);
  InsertionSpec ins;
  ins.region = Region::box(d.lo, d.hi);
  ins.count = n;
  ins.size = SizeDistribution::fixed_diameter(1.36e-3);
  ins.seed = seed;
  insert_particles(s, ins);
  const CounterRng rng(seed, 9);
  ParticleStore& p = s.particles_mut();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a) p.v[i][a] = speed * (2 * rng.uniform(3 * p.id[i] + a) - 1);
  return s;
}

// A cohesive settling scene with walls: periodic in x and y, floor, servo lid, gravity.
using test::walled_scene;

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_state(const DemState& a, const DemState& b) {
  return a.step == b.step && same_bytes(a.id, b.id) && same_bytes(a.x, b.x) && same_bytes(a.v, b.v) &&
         same_bytes(a.omega, b.omega) && same_bytes(a.f, b.f) && same_bytes(a.torque, b.torque) &&
         same_bytes(a.contact_ids, b.contact_ids) && same_bytes(a.contact_shear, b.contact_shear) &&
         same_bytes(a.wall_force, b.wall_force) && same_bytes(a.wall_origin, b.wall_origin) &&
         same_bytes(a.wall_contact_shear, b.wall_contact_shear);
}

}  // namespace

TEST_CASE("elastic frictionless gas conserves energy to 1e-6 over 1e4 steps") {
  DemSystem s = gas(1.0, 0.0, 0.008, 100, 3.5e-7, 0.3);  // dt = t_c/600 at 0.3 m/s
  s.setup();
  const double e0 = kinetic_energy(s).total() + elastic_energy(s);
  double worst = 0;
  Index in_contact = 0;  // sum over all steps of the number of touching pairs
  for (int k = 0; k < 10000; ++k) {
    s.step();
    in_contact += mean_coordination(s).contacts;
    const double e = kinetic_energy(s).total() + elastic_energy(s);
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  MESSAGE("max relative energy error over 1e4 steps: " << worst << "; pair-steps in contact: " << in_contact);
  CHECK(in_contact > 20000);  // a few dozen collisions of ~700 steps each
  CHECK(worst < 1e-6);
  CHECK(s.rebuild_count() > 1);
}

TEST_CASE("identical bytes for 1 and 2 threads (cohesion, walls, servo, periodic, gravity)") {
  const DemSystem base = walled_scene(1500);
  DemState r1, r2;
  {
    DemSystem s = base;
    tbb::task_arena a(1);
    a.execute([&] { s.run(300); });
    r1 = s.state();
  }
  {
    DemSystem s = base;
    tbb::task_arena a(2);
    a.execute([&] { s.run(300); });
    r2 = s.state();
  }
  CHECK(r1.contact_ids.size() > 100);
  CHECK(same_state(r1, r2));
}

TEST_CASE("checkpoint: state round trip continues bit for bit") {
  DemSystem a = walled_scene(600);
  a.run(150);
  const DemState mid = a.state();
  a.run(150);
  const DemState end_a = a.state();

  DemSystem b = walled_scene(600);  // same scene definition (walls), any particle state
  b.set_state(mid);
  CHECK(same_state(b.state(), mid));
  b.run(150);
  CHECK(same_state(b.state(), end_a));
}

TEST_CASE("contact history survives neighbour rebuilds and particle deletion") {
  auto oblique = [](bool rebuild_every_step, bool with_bystander) {
    DemSettings st;
    st.dt = 1e-7;
    DemSystem s(test::box_domain(0.005), test::paper_material(0.5, 0.3), st);
    s.add_particle(0, 0, Vec3(-0.6801e-3, 0, 0), 0.68e-3, Vec3(0.1, 0.05, 0));
    s.add_particle(1, 0, Vec3(0.6801e-3, 0, 0), 0.68e-3, Vec3(-0.1, 0, 0.02));
    if (with_bystander) s.add_particle(2, 0, Vec3(0, 0, 0.004), 0.68e-3);
    for (int k = 0; k < 5000; ++k) {
      if (rebuild_every_step) s.request_rebuild();
      if (with_bystander && k == 1000) s.delete_particles(Region::box(Vec3(-1e-3, -1e-3, 3e-3), Vec3(1e-3, 1e-3, 5e-3)), true);
      s.step();
    }
    const auto& p = s.particles();
    const std::size_t i = p.id[0] == 0 ? 0 : 1;
    return std::make_pair(p.v[i], p.omega[i]);
  };
  const auto ref = oblique(false, false);
  CHECK(ref.second.norm() > 1.0);  // friction acted
  const auto rb = oblique(true, false);
  const auto del = oblique(false, true);
  CHECK(rb.first == ref.first);
  CHECK(rb.second == ref.second);
  // With a bystander the pair's owner (smaller index) may flip after sorting: same physics,
  // different rounding.
  CHECK((del.first - ref.first).norm() < 1e-12 * ref.first.norm());
  CHECK((del.second - ref.second).norm() < 1e-12 * ref.second.norm());
}

TEST_CASE("periodic boundary: a collision across the face equals one in the middle") {
  auto collide = [](double x0) {
    Domain d;
    d.lo = Vec3::Zero();
    d.hi = Vec3::Constant(0.008);
    d.periodic = {true, true, true};
    DemSettings st;
    st.dt = 1e-7;
    DemSystem s(d, test::paper_material(0.5, 0.7), st);
    auto wrap = [](double x) { return x - 0.008 * std::floor(x / 0.008); };
    s.add_particle(0, 0, Vec3(wrap(x0 - 0.6801e-3), 0.004, 0.004), 0.68e-3, Vec3(0.1, 0, 0));
    s.add_particle(1, 0, Vec3(wrap(x0 + 0.6801e-3), 0.004, 0.004), 0.68e-3, Vec3(-0.1, 0, 0));
    s.run(4500);
    const auto& p = s.particles();
    return p.v[p.id[0] == 0 ? 0 : 1].x();
  };
  const double mid = collide(0.004), edge = collide(0.0);
  CHECK(mid < -0.04);  // rebounded
  CHECK(edge == doctest::Approx(mid).epsilon(1e-12));
}

TEST_CASE("particles leaving a non-periodic domain are reported and removed") {
  DemSettings st;
  st.dt = 1e-5;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.5, 0.7), st);
  s.add_particle(10, 0, Vec3(0.004, 0, 0), 0.5e-3, Vec3(1.0, 0, 0));
  s.add_particle(11, 0, Vec3(-0.002, 0, 0), 0.5e-3);
  s.run(300);
  REQUIRE(s.lost_particles().size() == 1);
  CHECK(s.lost_particles()[0].id == 10);
  CHECK(s.particles().size() == 1);
  CHECK(s.particles().id[0] == 11);
}

TEST_CASE("ids given out of order: a duplicate is refused, an id freed by a deletion can be used again") {
  const MaterialTable mt({Material{}});
  DemSettings st;
  st.dt = 1e-6;
  DemSystem s(test::box_domain(0.05), mt, st);
  s.add_particle(7, 0, Vec3(0.01, 0, 0), 1e-3);
  s.add_particle(3, 0, Vec3(-0.01, 0, 0), 1e-3);  // below next_id: goes through the id set
  CHECK_THROWS_AS(s.add_particle(3, 0, Vec3(0, 0.01, 0), 1e-3), InputError);
  CHECK_THROWS_AS(s.add_particle(7, 0, Vec3(0, 0.01, 0), 1e-3), InputError);
  s.add_particle(5, 0, Vec3(0, 0.02, 0), 1e-3);
  CHECK_THROWS_AS(s.add_particle(5, 0, Vec3(0, -0.02, 0), 1e-3), InputError);
  s.delete_particles(Region::box(Vec3(-0.02, -0.01, -0.01), Vec3(-0.005, 0.01, 0.01)), true);  // removes id 3
  REQUIRE(s.particles().size() == 2);
  CHECK(s.add_particle(3, 0, Vec3(-0.01, 0, 0), 1e-3) == 3);
  CHECK(s.particles().size() == 3);
}

TEST_CASE("bench scene tiled 2 x 2 x 1: four times the grains, same packing fraction and contacts per grain") {
  DemBenchOptions opt;
  opt.particles = 300;
  opt.growth_steps = 2000;
  opt.relax_steps = 1000;
  const DemBenchScene base = build_dem_bench_scene(opt);
  const DemBenchScene t = tile_dem_bench_scene(base, 1200, opt);
  const Real side = base.system.domain().length().x();
  CHECK(t.system.particles().size() == 4 * base.system.particles().size());
  CHECK(t.system.domain().length().x() == doctest::Approx(2 * side));
  CHECK(t.system.domain().length().y() == doctest::Approx(2 * side));
  CHECK(t.system.domain().length().z() == doctest::Approx(side));
  CHECK(t.packing_fraction == doctest::Approx(base.packing_fraction).epsilon(1e-6));
  // Contacts across the tiles' faces are found (a missing face would lose several percent).
  REQUIRE(base.coordination > 3);
  CHECK(t.coordination == doctest::Approx(base.coordination).epsilon(1e-3));
}
