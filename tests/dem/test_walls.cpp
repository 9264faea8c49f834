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
#include <numbers>

using namespace softsand;
using namespace softsand::dem;

TEST_CASE("servo wall holds its target force within 1% on a static packing" * doctest::test_suite("physics")) {
  Domain d;
  d.lo = Vec3(0, 0, -0.001);
  d.hi = Vec3(0.007, 0.007, 0.02);
  d.periodic = {true, true, false};
  DemSettings st;
  st.dt = 4e-6;
  DemSystem s(d, test::paper_material(0.2, 0.5), st);
  const Index floor_id = s.add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
  const double target = 0.5;  // N, ~10 kPa on 49 mm^2
  const Index lid = s.add_wall(Wall::plane(Vec3(0, 0, 0.0165), -Vec3::UnitZ()).with_servo({target, 0.3, 0.2}));
  InsertionSpec ins;
  ins.region = Region::box(Vec3(0, 0, 0), Vec3(0.007, 0.007, 0.016));
  ins.count = 150;
  ins.size = SizeDistribution::fixed_diameter(1.36e-3);
  insert_particles(s, ins);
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
