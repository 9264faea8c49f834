// Bad input is refused with a clear error; time-step estimates; insertion; file formats.
#include "core/error.hpp"
#include "dem/dem_system.hpp"
#include "dem/insertion.hpp"
#include "dem/measure.hpp"
#include "dem/particle_io.hpp"
#include "dem/time_step.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

using namespace softsand;
using namespace softsand::dem;

namespace {
std::string tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("softsand_test_dem_" + name)).string();
}
}  // namespace

TEST_CASE("bad input: negative radius, particle outside the domain, unknown type, duplicate id") {
  DemSettings st;
  st.dt = 1e-6;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.5, 0.5), st);
  CHECK_THROWS_WITH_AS(s.add_particle(0, 0, Vec3::Zero(), -1e-3), doctest::Contains("radius must be > 0"), InputError);
  CHECK_THROWS_WITH_AS(s.add_particle(1, 0, Vec3(0.006, 0, 0), 1e-3), doctest::Contains("outside the domain"), InputError);
  CHECK_THROWS_AS(s.add_particle(2, 3, Vec3::Zero(), 1e-3), InputError);
  s.add_particle(5, 0, Vec3::Zero(), 1e-4);
  CHECK_THROWS_WITH_AS(s.add_particle(5, 0, Vec3(0.001, 0, 0), 1e-4), doctest::Contains("duplicate"), InputError);
  // A CSV with a negative radius names the file and line.
  const std::string f = tmp("neg.csv");
  std::ofstream(f) << "id,type,x,y,z,radius\n0,0,0,0,0,0.001\n1,0,0.002,0,0,-0.001\n";
  CHECK_THROWS_WITH_AS(read_particles_csv(f), doctest::Contains("neg.csv:3"), InputError);
  std::remove(f.c_str());
}

TEST_CASE("bad input: coincident grains are refused naming both, overlapping ones are kept") {
  DemSettings st;
  st.dt = 1e-6;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.5, 0.5), st);
  std::vector<ParticleRecord> r(3);
  r[0].id = 4, r[0].x = Vec3(0, 0, 0), r[0].radius = 5e-4;
  r[1].id = 9, r[1].x = Vec3(9e-4, 0, 0), r[1].radius = 5e-4;  // 10% overlap: a packed file, accepted
  r[2].id = 11, r[2].x = Vec3(1e-5, 0, 0), r[2].radius = 2e-4;  // centre 10 um from grain 4's
  CHECK_THROWS_WITH_AS(add_particles(s, r), doctest::Contains("grains 4 and 11"), InputError);
  CHECK(s.particles().size() == 0);  // refused before any grain is added
  r.pop_back();
  add_particles(s, r);
  CHECK(s.particles().size() == 2);
}

TEST_CASE("bad input: a particle file that is a directory, a device or has an overflowing number") {
  const std::string d = tmp("dir.csv");
  std::filesystem::create_directories(d);
  CHECK_THROWS_WITH_AS(read_particles_csv(d), doctest::Contains("is a directory"), InputError);
  CHECK_THROWS_WITH_AS(read_liggghts_data("/dev/zero"), doctest::Contains("not a regular file"), InputError);
  CHECK_THROWS_AS(read_particles_csv(tmp("missing.csv")), InputError);
  const std::string f = tmp("big.csv");
  std::ofstream(f) << "id,type,x,y,z,radius\n0,0,1e400,0,0,0.001\n";
  CHECK_THROWS_WITH_AS(read_particles_csv(f), doctest::Contains("big.csv:2: '1e400' overflows"), InputError);
  std::remove(f.c_str());
}

TEST_CASE("bad input: an insertion that cannot fit stops with a clear error") {
  DemSettings st;
  st.dt = 1e-6;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.5, 0.5), st);
  InsertionSpec ins;
  ins.region = Region::box(Vec3::Constant(-0.002), Vec3::Constant(0.002));
  ins.size = SizeDistribution::fixed_diameter(1e-3);
  ins.count = 500;  // solid fraction 4: refused at once
  CHECK_THROWS_WITH_AS(insert_particles(s, ins), doctest::Contains("cannot reach"), InputError);
  ins.count = 40;  // fraction 0.33: random insertion jams; bounded attempts
  ins.max_attempts = 200;
  CHECK_THROWS_WITH_AS(insert_particles(s, ins), doctest::Contains("found no free position in 200 attempts"), InputError);
}

TEST_CASE("time step: estimates reproduce the LIGGGHTS stability measurements") {
  const double rmin = 0.45e-3, rmean = 0.6815e-3;
  TimeStepOptions opt;
  opt.coordination = 5.0;
  // Paper material, e = 0.055: stable at 0.13 t_R, energy gain at 0.15, blow-up at 0.21.
  const TimeStepReport r = recommend_time_step(test::paper_material(0.055, 0.7), rmin, rmean, opt);
  MESSAGE(r.text);
  CHECK(r.rayleigh == doctest::Approx(rayleigh_time(rmin, 2650, 1e7, 0.15)));
  CHECK(r.recommended < 0.13 * r.rayleigh);
  CHECK(r.limit < 0.21 * r.rayleigh);
  CHECK(r.limit > 0.13 * r.rayleigh);
  CHECK_THROWS_WITH_AS(check_time_step(0.21 * r.rayleigh, r), doctest::Contains("stability limit"), InputError);
  CHECK(check_time_step(0.9 * r.recommended, r).empty());
  CHECK_FALSE(check_time_step(0.5 * (r.recommended + r.limit), r).empty());  // warned
  // e = 0.5-0.9: measured stable at 0.21-0.31 t_R, so the limit must not forbid 0.21 t_R.
  for (double e : {0.5, 0.9}) {
    const TimeStepReport q = recommend_time_step(test::paper_material(e, 0.7), rmin, rmean, opt);
    CHECK(q.limit > 0.21 * q.rayleigh);
    CHECK_NOTHROW(check_time_step(0.21 * q.rayleigh, q));
    CHECK(q.recommended >= 0.19 * q.rayleigh);  // here capped by t_c/20 at 0.1 m/s
  }
  // The bench's dt = 4e-6 s is about 10% of t_R and below the recommendation.
  CHECK(4e-6 / r.rayleigh == doctest::Approx(0.103).epsilon(0.02));
}

TEST_CASE("bad input: a time step far above the stability limit stops the run (watchdog)") {
  // A dense cohesionless pack at 3x the stability limit: the watchdog must stop it with
  // InstabilityError naming a particle, before anything is written as non-finite.
  Domain d;
  d.lo = Vec3::Zero();
  d.hi = Vec3::Constant(0.006);
  d.periodic = {true, true, true};
  DemSettings st;
  st.dt = 4e-6;
  st.watchdog_every = 10;
  DemSystem s(d, test::paper_material(0.055, 0.7), st);
  InsertionSpec ins;
  ins.region = Region::box(d.lo, d.hi);
  ins.count = 60;
  ins.size = SizeDistribution::fixed_diameter(1.36e-3 * 0.85);
  insert_particles(s, ins);
  // Grow the particles into a strongly overlapping pack.
  ParticleStore& p = s.particles_mut();
  for (std::size_t i = 0; i < p.size(); ++i) p.set_radius(i, p.radius[i] / 0.85 * 1.12);
  const TimeStepReport r = recommend_time_step(s);
  DemSystem s2 = s;
  s.set_time_step(3 * r.limit);
  CHECK_THROWS_WITH_AS(s.run(5000), doctest::Contains("particle id"), InstabilityError);
  // The same with the motion and overlap limits out of the way: the energy-growth test fires.
  s2.set_time_step(2.0 * r.limit);
  s2.set_watchdog_limits(1e9, 1e9);
  CHECK_THROWS_WITH_AS(s2.run(20000), doctest::Contains("kinetic energy grew"), InstabilityError);
}

TEST_CASE("insertion: reproducible, non-overlapping, inside the region, paper size distribution") {
  auto make = [] {
    DemSettings st;
    st.dt = 1e-6;
    DemSystem s(test::box_domain(0.02), test::paper_material(0.5, 0.5), st);
    InsertionSpec ins;
    ins.region = Region::cylinder(Vec3::Zero(), 2, 0.01, -0.01, 0.01);
    ins.count = 1000;
    ins.size = SizeDistribution::paper();
    ins.seed = 42;
    insert_particles(s, ins);
    return s;
  };
  const DemSystem a = make(), b = make();
  CHECK(a.particles().x == b.particles().x);
  const auto& p = a.particles();
  double dmin = 1, dmax = 0, dsum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dd = 2 * p.radius[i];
    dmin = std::min(dmin, dd);
    dmax = std::max(dmax, dd);
    dsum += dd;
    CHECK(std::hypot(p.x[i].x(), p.x[i].y()) + p.radius[i] <= 0.01 + 1e-15);
    for (std::size_t j = i + 1; j < p.size(); ++j) CHECK((p.x[i] - p.x[j]).norm() >= p.radius[i] + p.radius[j]);
  }
  CHECK(dmin >= 0.9e-3);
  CHECK(dmax <= 1.8e-3);
  // Mean of N(1.363, 0.3) truncated to [0.9, 1.8] mm is about 1.36 mm.
  CHECK(dsum / static_cast<double>(p.size()) == doctest::Approx(1.36e-3).epsilon(0.02));
  // Packing fraction of the cylinder by the sampled/exact method equals the sum of volumes here.
  double vol = 0;
  for (double r : p.radius) vol += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  CHECK(packing_fraction(a, Region::cylinder(Vec3::Zero(), 2, 0.01, -0.01, 0.01)) ==
        doctest::Approx(vol / (std::numbers::pi * 1e-4 * 0.02)).epsilon(1e-12));
  // A half-space box cutting through spheres: the sampled fraction is close to half.
  const double half = packing_fraction(a, Region::box(Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.0, 0.02)));
  CHECK(half * (0.04 * 0.02 * 0.04) == doctest::Approx(vol / 2).epsilon(0.03));
}

TEST_CASE("particle files: CSV and LIGGGHTS data round trips") {
  DemSettings st;
  st.dt = 1e-6;
  Domain d = test::box_domain(0.01);
  d.periodic = {true, false, false};
  DemSystem s(d, test::paper_material(0.5, 0.5), st);
  s.add_particle(0, 0, Vec3(0.001, 0.002, 0.003), 0.6e-3, Vec3(0.1, 0.2, 0.3));
  s.add_particle(7, 0, Vec3(-0.004, 0, 0.001), 0.7e-3, Vec3(0, 0, -1), Vec3(1, 2, 3));
  const std::string c = tmp("p.csv"), l = tmp("p.data");
  write_particles_csv(c, s);
  const auto rc = read_particles_csv(c);
  REQUIRE(rc.size() == 2);
  CHECK(rc[1].id == 7);
  CHECK(rc[1].x == s.particles().x[1]);
  CHECK(rc[1].radius == s.particles().radius[1]);
  CHECK(rc[0].v == s.particles().v[0]);
  write_liggghts_data(l, s);
  const LiggghtsData ld = read_liggghts_data(l);
  REQUIRE(ld.atoms.size() == 2);
  CHECK(ld.lo == d.lo);
  CHECK(ld.hi == d.hi);
  CHECK(ld.atoms[1].id == 7);
  CHECK(ld.atoms[1].radius == doctest::Approx(0.7e-3).epsilon(1e-15));
  CHECK(ld.atoms[1].density == doctest::Approx(2650).epsilon(1e-12));
  CHECK(ld.atoms[1].omega == Vec3(1, 2, 3));
  DemSystem s2(d, test::paper_material(0.5, 0.5), st);
  add_particles(s2, ld.atoms);
  CHECK(s2.particles().x == s.particles().x);
  std::remove(c.c_str());
  std::remove(l.c_str());
}

TEST_CASE("regions: octagonal prism and cylinder geometry") {
  const Region oct = Region::octagonal_prism(Vec3::Zero(), 2, 0.01, -0.005, 0.005);
  CHECK(oct.volume() == doctest::Approx(8 * 1e-4 * std::tan(std::numbers::pi / 8) * 0.01));
  CHECK(oct.signed_distance(Vec3::Zero()) == doctest::Approx(0.005));      // limited by the ends
  CHECK(oct.signed_distance(Vec3(0.009, 0, 0)) == doctest::Approx(0.001));  // face at x = 0.01
  CHECK_FALSE(oct.contains(Vec3(0.0101, 0, 0)));
  // Towards a vertex (22.5 deg) the prism reaches the circumradius 0.01/cos(22.5 deg) = 0.01082.
  const Vec3 vdir(std::cos(std::numbers::pi / 8), std::sin(std::numbers::pi / 8), 0);
  CHECK(oct.contains(0.0105 * vdir));
  CHECK_FALSE(oct.contains(0.0110 * vdir));
  const Region cyl = Region::cylinder(Vec3(0.001, 0, 0), 0, 0.002, 0, 0.01);  // axis x
  CHECK(cyl.contains(Vec3(0.005, 0.0019, 0)));
  CHECK_FALSE(cyl.contains(Vec3(0.005, 0.0021, 0)));
  CHECK_FALSE(cyl.contains(Vec3(-0.0001, 0, 0)));
}

TEST_CASE("measurements: Eq. (4) stress, coordination with rattlers, kinetic energy") {
  DemSettings st;
  st.dt = 1e-7;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.5, 0.5), st);
  const double R = 0.5e-3, gap = 2 * R - 1e-5;  // overlap 10 um
  s.add_particle(0, 0, Vec3(-gap / 2, 0, 0), R);
  s.add_particle(1, 0, Vec3(gap / 2, 0, 0), R);
  s.add_particle(2, 0, Vec3(0, 0.003, 0), R, Vec3(0.1, 0, 0));  // a rattler
  s.setup();
  const double ys = test::paper_material(0.5, 0.5).pp(0, 0).y_eff;
  const double F = 4.0 / 3.0 * ys * std::sqrt(R / 2) * std::pow(1e-5, 1.5);
  const auto S = particle_stress(s);
  const double V = 4.0 / 3.0 * std::numbers::pi * R * R * R;
  REQUIRE(S.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    if (s.particles().id[i] == 2) {
      CHECK(S[i].norm() == 0.0);
    } else {
      CHECK(S[i](0, 0) == doctest::Approx(gap * F / (2 * V)).epsilon(1e-9));  // compressive > 0
      CHECK(std::abs(S[i](1, 1)) < 1e-12 * S[i](0, 0));
    }
  }
  CHECK(mean_stress_trace(s) == doctest::Approx(2.0 / 3.0 * gap * F / (2 * V)).epsilon(1e-9));
  const CoordinationStats cs = mean_coordination(s);
  CHECK(cs.mean_all == doctest::Approx(2.0 / 3.0));
  CHECK(cs.rattlers == 3);  // fewer than 2 contacts each
  CHECK(cs.contacts == 1);
  const double m = s.particles().mass[0];
  CHECK(kinetic_energy(s).translational == doctest::Approx(0.5 * m * 0.01));
  CHECK_FALSE(is_static(s, {1e-9, 0}));
}
