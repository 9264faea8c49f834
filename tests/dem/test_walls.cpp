// Walls: servo control, force reporting, shapes.
#include "dem/dem_system.hpp"
#include "dem/fields.hpp"
#include "dem/insertion.hpp"
#include "dem/measure.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <memory>
#include <numbers>

using namespace softsand;
using namespace softsand::dem;

namespace {

// 150 loose grains in a column periodic in x and y (7 x 7 mm) between a floor and a servo lid
// that presses with `lid_force` (at most 0.3 m/s, gain 0.2 m/s/N); dt = 4e-6 s.
struct LidColumn {
  std::unique_ptr<DemSystem> sys;
  Index floor = -1, lid = -1;
};
LidColumn lid_column(double cohesion, double lid_force) {
  Domain d;
  d.lo = Vec3(0, 0, -0.001);
  d.hi = Vec3(0.007, 0.007, 0.02);
  d.periodic = {true, true, false};
  DemSettings st;
  st.dt = 4e-6;
  LidColumn c;
  c.sys = std::make_unique<DemSystem>(d, test::paper_material(0.2, 0.5, cohesion), st);
  c.floor = c.sys->add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
  c.lid = c.sys->add_wall(Wall::plane(Vec3(0, 0, 0.0165), -Vec3::UnitZ()).with_servo({lid_force, 0.3, 0.2}));
  InsertionSpec ins;
  ins.region = Region::box(Vec3(0, 0, 0), Vec3(0.007, 0.007, 0.016));
  ins.count = 150;
  ins.size = SizeDistribution::fixed_diameter(1.36e-3);
  insert_particles(*c.sys, ins);
  return c;
}

}  // namespace

TEST_CASE("servo wall holds its target force within 1% on a static packing" * doctest::test_suite("physics")) {
  const double target = 0.5;  // N, ~10 kPa on 49 mm^2
  LidColumn c = lid_column(0.0, target);
  DemSystem& s = *c.sys;
  const Index floor_id = c.floor, lid = c.lid;
  s.run(32000);  // lid travels ~9.5 mm at gain x target = 0.1 m/s, then settles
  double worst = 0, mean_floor = 0;
  for (int k = 0; k < 50; ++k) {
    s.run(20);
    worst = std::max(worst, std::abs(s.wall(lid).normal_load() - target) / target);
    mean_floor += s.wall(floor_id).normal_load() / 50;
  }
  MESSAGE("servo: worst relative error over the last 1000 steps " << worst << ", lid at z = " << s.wall(lid).origin.z()
                                                                << " m, kinetic energy " << kinetic_energy(s).total());
  CHECK(worst < 0.01);
  CHECK(mean_floor == doctest::Approx(target).epsilon(0.01));  // no gravity: the floor carries the same load
  CHECK(mean_coordination(s).mean_all > 3.0);
}

TEST_CASE("a servo asked for a gain above its stability limit settles on its target") {
  // A sphere between a floor and a servo lid, no gravity. The requested gain (100 m/s/N) times
  // the contact's dashpot is far above 1: uncapped, the lid chatters between +-max_speed one
  // step each way and stands off its target. Capped, the lid comes to rest where both
  // contacts carry the target: (4/3) Y* sqrt(R) dn^1.5 = F.
  DemSettings st;
  st.dt = 1e-6;
  DemSystem s(test::box_domain(0.01), test::paper_material(0.5, 0.5), st);
  const double R = 0.5e-3, target = 2e-3, gain = 100.0;
  const Index floor_id = s.add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
  const Index lid = s.add_wall(Wall::plane(Vec3(0, 0, 2 * R + 1e-5), -Vec3::UnitZ()).with_servo({target, 0.01, gain}));
  s.add_particle(0, 0, Vec3(0, 0, R), R);
  s.run(20000);
  const Wall& w = s.wall(lid);
  CHECK(w.contact_damping * gain > 1.0);  // the scene is beyond the uncapped servo's limit
  CHECK(w.servo_gain(st.dt) < gain);
  double worst = 0, fastest = 0;
  for (int k = 0; k < 100; ++k) {
    s.step();
    worst = std::max(worst, std::abs(s.wall(lid).normal_load() - target) / target);
    fastest = std::max(fastest, s.wall(lid).velocity.norm());
  }
  CHECK(worst < 1e-6);
  CHECK(fastest < 1e-8);  // at rest, not chattering at max_speed
  CHECK(s.wall(floor_id).normal_load() == doctest::Approx(target).epsilon(1e-6));
  const double dn = std::pow(target / ((4.0 / 3.0) * s.materials().pw(0, 0).y_eff * std::sqrt(R)), 2.0 / 3.0);
  CHECK(s.wall(lid).origin.z() == doctest::Approx(2 * R - 2 * dn).epsilon(1e-9));
}

TEST_CASE("a seating servo (small target, derived gain) brings a cemented pack's lid to its target" *
          doctest::test_suite("physics")) {
  // The ucs_small seating stage in small: 2 mN at max_speed 0.01 m/s gives the derived gain
  // 5 m/s/N; against the dashpots of a cemented pack's top layer that is above the limit
  // (seed 3 of ucs_small stood still at -0.45 mN for 1.8 s before the gain was capped).
  LidColumn c = lid_column(3e5, 0.5);
  DemSystem& s = *c.sys;
  const Index lid = c.lid;
  s.run(32000);  // compacted and cemented under 0.5 N (as the test above)
  const double target = 2e-3, max_speed = 0.01;
  s.wall(lid).with_servo({target, max_speed, max_speed / target});
  s.run(40000);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    s.step();
    worst = std::max(worst, std::abs(s.wall(lid).normal_load() - target) / target);
  }
  MESSAGE("lid at " << s.wall(lid).origin.z() << " m, load " << s.wall(lid).normal_load() << " N, speed "
                    << s.wall(lid).velocity.z() << " m/s, kinetic energy " << kinetic_energy(s).total() << " J");
  MESSAGE("seating servo: contact dashpot " << s.wall(lid).contact_damping << " N s/m, gain in use "
                                            << s.wall(lid).servo_gain(s.settings().dt) << " m/s/N, worst error " << worst);
  CHECK(s.wall(lid).contact_damping * max_speed / target > 1.0);
  CHECK(worst < 0.05);
}

TEST_CASE("wall force and torque: a resting sphere on an inclined rectangle") {
  DemSettings st;
  st.dt = 1e-6;
  st.gravity = true;
  DemSystem s(test::box_domain(0.01), test::paper_material(0.055, 0.9), st);
  // Horizontal rectangle at z = 0 centred at the origin; sphere resting off-centre at x = 2 mm.
  const Index w = s.add_wall(Wall::rectangle(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 0.004, 0.004));
  s.add_particle(0, 0, Vec3(0.002, 0, 0.68e-3), 0.68e-3);
  s.run(20000);
  const double weight = s.particles().mass[0] * 9.81;
  CHECK(s.wall(w).force.z() == doctest::Approx(-weight).epsilon(1e-6));
  // Moment of the load about the wall centre: r x F = (0.002, 0, 0) x (0, 0, -W) = (0, 0.002 W, 0).
  CHECK(s.wall(w).torque.y() == doctest::Approx(0.002 * weight).epsilon(1e-4));
}

TEST_CASE("cylinder walls keep particles inside and outside, octagon pistons face the centre") {
  DemSettings st;
  st.dt = 2e-6;
  DemSystem s(test::box_domain(0.02), test::paper_material(0.5, 0.5), st);
  s.add_wall(Wall::cylinder(Vec3::Zero(), Vec3::UnitZ(), 0.005, true));
  s.add_wall(Wall::cylinder(Vec3::Zero(), Vec3::UnitZ(), 0.002, false));
  s.add_particle(0, 0, Vec3(0.0035, 0, 0), 0.5e-3, Vec3(0.5, 0, 0));
  s.add_particle(1, 0, Vec3(-0.0035, 0, 0), 0.5e-3, Vec3(0.5, 0, 0));
  s.run(20000);
  for (const Vec3& x : s.particles().x) {
    const double rho = std::hypot(x.x(), x.y());
    CHECK(rho < 0.005);
    CHECK(rho > 0.002);
  }
  const std::vector<Wall> oct = octagon_pistons(Vec3::Zero(), 2, 0.01, 0.005);
  REQUIRE(oct.size() == 8);
  for (const Wall& w : oct) {
    CHECK(w.normal.dot(-w.origin.normalized()) == doctest::Approx(1.0));
    CHECK(w.origin.norm() == doctest::Approx(0.01));
  }
  // Output mesh: 2 triangles per rectangle, 2 per cylinder segment.
  for (const Wall& w : oct) s.add_wall(w);
  const WallMesh m = wall_mesh(s, 16);
  CHECK(m.triangles.size() == 2 * 16 * 2 + 8 * 2);
  CHECK(m.wall_id.size() == m.triangles.size());
}

TEST_CASE("velocity-controlled wall moves and walls can be removed between stages") {
  DemSettings st;
  st.dt = 1e-6;
  DemSystem s(test::box_domain(0.01), test::paper_material(0.5, 0.5), st);
  const Index w = s.add_wall(Wall::plane(Vec3(0, 0, -0.005), Vec3::UnitZ()).with_velocity(Vec3(0, 0, 0.1)));
  s.add_particle(0, 0, Vec3(0, 0, 0), 0.5e-3);
  s.run(1000);
  CHECK(s.wall(w).origin.z() == doctest::Approx(-0.005 + 0.1 * 1e-3).epsilon(1e-9));
  s.remove_wall(w);
  CHECK(s.walls().empty());
  s.run(10);
  CHECK_THROWS_AS(s.wall(w), InputError);
}
