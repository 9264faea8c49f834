// Two-body collisions against Hertz theory and LIGGGHTS 3.8 (tests/dem/reference).
#include "dem/contact_model.hpp"
#include "dem/dem_system.hpp"
#include "dem/time_step.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <numbers>

using namespace softsand;
using namespace softsand::dem;
using softsand::dem::test::CollisionRecorder;
using softsand::dem::test::Reference;

namespace {

constexpr double kR = 0.68e-3;
constexpr double kRho = 2650.0;

struct ImpactResult {
  double contact_time, max_overlap, restitution;
  Vec3 v_after, omega_after;
};

// Scene pp_normal_*: two spheres at (-+0.6801 mm, 0, 0) approaching at -+0.1 m/s.
ImpactResult pair_impact(double e, double dt, long steps) {
  DemSettings st;
  st.dt = dt;
  DemSystem s(test::box_domain(0.005), test::paper_material(e, 0.7), st);
  s.add_particle(0, 0, Vec3(-0.6801e-3, 0, 0), kR, Vec3(0.1, 0, 0));
  s.add_particle(1, 0, Vec3(0.6801e-3, 0, 0), kR, Vec3(-0.1, 0, 0));
  CollisionRecorder rec;
  auto overlap = [&] {
    const auto& p = s.particles();
    return p.radius[0] + p.radius[1] - (p.x[0] - p.x[1]).norm();
  };
  rec.record(0, overlap());
  for (long k = 1; k <= steps; ++k) {
    s.step();
    rec.record(s.time(), overlap());
  }
  const auto& p = s.particles();
  const std::size_t i0 = p.id[0] == 0 ? 0 : 1, i1 = 1 - i0;
  return {rec.contact_time(), rec.max_d, (p.v[i1].x() - p.v[i0].x()) / 0.2, p.v[i0], p.omega[i0]};
}

// Scene pw_normal_* / pw_oblique_*: a sphere at (0, 0, 0.6801 mm) onto the plane z = 0.
ImpactResult wall_impact(double e, double mu, double theta_deg, double dt, long steps) {
  DemSettings st;
  st.dt = dt;
  DemSystem s(test::box_domain(0.005), test::paper_material(e, mu), st);
  s.add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
  const double th = theta_deg * std::numbers::pi / 180;
  s.add_particle(0, 0, Vec3(0, 0, 0.6801e-3), kR, Vec3(0.1 * std::sin(th), 0, -0.1 * std::cos(th)));
  CollisionRecorder rec;
  auto overlap = [&] { return s.particles().radius[0] - s.particles().x[0].z(); };
  rec.record(0, overlap());
  for (long k = 1; k <= steps; ++k) {
    s.step();
    rec.record(s.time(), overlap());
  }
  const auto& p = s.particles();
  return {rec.contact_time(), rec.max_d, p.v[0].z() / (0.1 * std::cos(th)), p.v[0], p.omega[0]};
}

double mass() { return kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR; }
double ystar() { return 1e7 / (2 * (1 - 0.15 * 0.15)); }

}  // namespace

TEST_CASE("contact law: beta and coefficients match the LIGGGHTS formulas") {
  const MaterialTable t = test::paper_material(0.5, 0.7);
  const PairCoeffs& c = t.pp(0, 0);
  CHECK(c.y_eff == doctest::Approx(5115089.514066496).epsilon(1e-14));
  CHECK(c.g_eff == doctest::Approx(1175088.1316098708).epsilon(1e-14));
  const double le = std::log(0.5);
  CHECK(c.beta == doctest::Approx(le / std::sqrt(le * le + std::numbers::pi * std::numbers::pi)).epsilon(1e-15));
  // SJKR area: the lens circle of two unit spheres at distance 1.9 has radius^2 = 1 - 0.95^2.
  CHECK(overlap_area(1.9, 1.0, 1.0) == doctest::Approx(std::numbers::pi * (1 - 0.95 * 0.95)).epsilon(1e-13));
}

TEST_CASE("normal sphere-sphere impact, undamped: contact time and max overlap vs Hertz (1%)") {
  const double dt = 1e-7;
  const ImpactResult r = pair_impact(1.0, dt, 4500);
  const double reff = kR / 2, meff = mass() / 2;
  const double dmax = hertz_max_overlap(reff, meff, ystar(), 0.2);
  const double tc = hertz_contact_time(reff, meff, ystar(), 0.2);
  CHECK(r.max_overlap == doctest::Approx(dmax).epsilon(0.01));
  CHECK(r.contact_time == doctest::Approx(tc).epsilon(0.01));
  CHECK(r.restitution == doctest::Approx(1.0).epsilon(1e-4));
  // Hand values of tests/dem/reference/README.md section 4.
  CHECK(dmax == doctest::Approx(1.3693293557e-05).epsilon(1e-9));
  CHECK(tc == doctest::Approx(2.0151565558e-04).epsilon(1e-9));
}

TEST_CASE("normal sphere-wall impact, undamped: contact time and max overlap vs Hertz (1%)") {
  const ImpactResult r = wall_impact(1.0, 0.7, 0.0, 1e-7, 5500);
  const double dmax = hertz_max_overlap(kR, mass(), ystar(), 0.1);
  const double tc = hertz_contact_time(kR, mass(), ystar(), 0.1);
  CHECK(r.max_overlap == doctest::Approx(dmax).epsilon(0.01));
  CHECK(r.contact_time == doctest::Approx(tc).epsilon(0.01));
  CHECK(dmax == doctest::Approx(9.034204586e-06).epsilon(1e-9));
}

TEST_CASE("restitution with damping vs LIGGGHTS 3.8 (same scene, same dt)") {
  const Reference& ref = Reference::get();
  // The reference is committed (tests/dem/reference): missing, it is a failure, not a skip.
  REQUIRE_MESSAGE(ref.available(), "LIGGGHTS reference " << ref.path() << " not found");
  // Identical law and integrator: agreement to rounding (measured ~1e-16 relative).
  {
    const ImpactResult r = pair_impact(0.5, 1e-7, 4500);
    CHECK(r.restitution == doctest::Approx(*ref.value("pp_normal_e0.5_dt1e-7", "restitution")).epsilon(1e-12));
    CHECK(r.contact_time == doctest::Approx(*ref.value("pp_normal_e0.5_dt1e-7", "contact_time")).epsilon(1e-9));
    CHECK(r.max_overlap == doctest::Approx(*ref.value("pp_normal_e0.5_dt1e-7", "max_overlap")).epsilon(1e-12));
  }
  // The paper's restitution, pair and wall, at LIGGGHTS' dt = 1e-8 s.
  {
    const ImpactResult r = pair_impact(0.055, 1e-8, 45000);
    CHECK(r.restitution == doctest::Approx(*ref.value("pp_normal_e0.055", "restitution")).epsilon(1e-12));
    CHECK(r.max_overlap == doctest::Approx(*ref.value("pp_normal_e0.055", "max_overlap")).epsilon(1e-12));
    CHECK(r.contact_time == doctest::Approx(*ref.value("pp_normal_e0.055", "contact_time")).epsilon(1e-9));
  }
  for (double e : {0.055, 0.5, 0.9}) {
    const std::string scene = "pw_normal_e" + std::string(e == 0.055 ? "0.055" : e == 0.5 ? "0.5" : "0.9");
    CAPTURE(scene);
    const ImpactResult r = wall_impact(e, 0.7, 0.0, 1e-8, 55000);
    CHECK(r.restitution == doctest::Approx(*ref.value(scene, "restitution")).epsilon(1e-12));
    CHECK(r.max_overlap == doctest::Approx(*ref.value(scene, "max_overlap")).epsilon(1e-12));
    CHECK(r.contact_time == doctest::Approx(*ref.value(scene, "contact_time")).epsilon(1e-9));
  }
}

TEST_CASE("Hertz with this damping gives a restitution close to the input e") {
  // Not exact for Hertz (beta is derived for a linear spring), but LIGGGHTS' choice of
  // beta with sqrt(5/6) makes it close; measured here at dt = 1e-7.
  for (double e : {0.055, 0.5, 0.9}) {
    CAPTURE(e);
    const ImpactResult r = pair_impact(e, 1e-7, 6000);
    CHECK(r.restitution == doctest::Approx(e).epsilon(2e-3));
  }
}

TEST_CASE("oblique wall impact with friction vs LIGGGHTS (10-80 deg, e = 0.5, mu = 0.3)") {
  const Reference& ref = Reference::get();
  // The reference is committed (tests/dem/reference): missing, it is a failure, not a skip.
  REQUIRE_MESSAGE(ref.available(), "LIGGGHTS reference " << ref.path() << " not found");
  for (int th : {10, 30, 45, 60, 80}) {
    const std::string scene = "pw_oblique_" + std::to_string(th) + "deg";
    CAPTURE(scene);
    const ImpactResult r = wall_impact(0.5, 0.3, th, 1e-8, 50000);
    CHECK(r.v_after.x() == doctest::Approx(*ref.value(scene, "vt_after")).epsilon(1e-12));
    CHECK(r.v_after.z() == doctest::Approx(*ref.value(scene, "vn_after")).epsilon(1e-12));
    CHECK(r.omega_after.y() == doctest::Approx(*ref.value(scene, "omega_y_after")).epsilon(1e-12));
  }
}

TEST_CASE("oblique wall impact: sliding and sticking regimes (Chung & Ooi 2011, test 6 style)") {
  const double mu = 0.3, e = 0.5;
  // Sliding throughout (large angle): the tangential impulse is mu times the normal one (rigid
  // body limit); LIGGGHTS' law takes |Fn| in the limit and adds unlimited damping while the
  // spring is below it, so the impulse comes out a few per cent above mu m (1+e) vn (README).
  {
    const double th = 80 * std::numbers::pi / 180;
    const ImpactResult r = wall_impact(e, mu, 80, 1e-8, 50000);
    const double vt0 = 0.1 * std::sin(th), vn0 = 0.1 * std::cos(th);
    const double jn = (r.v_after.z() + vn0);   // normal impulse / m
    const double jt = vt0 - r.v_after.x();     // tangential impulse / m
    CHECK(jt / (mu * jn) == doctest::Approx(1.0).epsilon(0.12));
    CHECK(jt / (mu * jn) > 1.0);
    // Rigid-body spin from the tangential impulse: omega = 5/2 jt / R.
    CHECK(r.omega_after.y() == doctest::Approx(2.5 * jt / kR).epsilon(2e-3));  // lever arm R - delta/2
    // Still sliding at the end: the contact point moves.
    CHECK(r.v_after.x() - kR * r.omega_after.y() > 0.01);
  }
  // Sticking (small angle): the sphere leaves rolling, contact-point velocity ~ 0, and the
  // tangential impulse is well below the Coulomb bound.
  {
    const double th = 10 * std::numbers::pi / 180;
    const ImpactResult r = wall_impact(e, mu, 10, 1e-8, 50000);
    const double vt0 = 0.1 * std::sin(th), vn0 = 0.1 * std::cos(th);
    const double jn = r.v_after.z() + vn0, jt = vt0 - r.v_after.x();
    CHECK(jt < mu * jn);
    CHECK(std::abs(r.v_after.x() - kR * r.omega_after.y()) < 0.1 * vt0);
  }
}

TEST_CASE("cohesive pair at rest settles where Hertz force = Ch A") {
  const double ch = 3e5;
  DemSettings st;
  st.dt = 1e-7;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.055, 0.7, ch), st);
  s.add_particle(0, 0, Vec3(-0.6795e-3, 0, 0), kR);
  s.add_particle(1, 0, Vec3(0.6795e-3, 0, 0), kR);
  s.run(40000);  // 4 ms as the LIGGGHTS scene
  const auto& p = s.particles();
  const double d = (p.x[0] - p.x[1]).norm();
  const double delta = 2 * kR - d;
  const double hertz = 4.0 / 3.0 * ystar() * std::sqrt(kR / 2) * std::pow(delta, 1.5);
  const double coh = ch * overlap_area(d, kR, kR);
  CHECK(hertz == doctest::Approx(coh).epsilon(1e-6));
  CHECK(std::abs(p.v[0].x()) < 1e-8);
  const Reference& ref = Reference::get();
  REQUIRE_MESSAGE(ref.available(), "LIGGGHTS reference " << ref.path() << " not found");
  CHECK(delta == doctest::Approx(*ref.value("cohesive_pair_Ch3e5", "equilibrium_overlap")).epsilon(1e-9));
}

TEST_CASE("cohesive sphere on a cohesive wall settles where Hertz force = Ch pi (R^2 - r^2)") {
  const double ch = 3e5;
  DemSettings st;
  st.dt = 1e-7;
  DemSystem s(test::box_domain(0.005), test::paper_material(0.055, 0.7, ch), st);
  s.add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
  s.add_particle(0, 0, Vec3(0, 0, 0.679e-3), kR);
  s.run(40000);
  const double z = s.particles().x[0].z();
  const double delta = kR - z;
  const double hertz = 4.0 / 3.0 * ystar() * std::sqrt(kR) * std::pow(delta, 1.5);
  CHECK(hertz == doctest::Approx(ch * std::numbers::pi * (kR * kR - z * z)).epsilon(1e-6));
  const Reference& ref = Reference::get();
  REQUIRE_MESSAGE(ref.available(), "LIGGGHTS reference " << ref.path() << " not found");
  CHECK(delta == doctest::Approx(*ref.value("pw_cohesive_Ch3e5", "equilibrium_overlap")).epsilon(1e-9));
}

TEST_CASE("Coulomb limit with cohesion sees the repulsive Hertz + damping force (LIGGGHTS default)") {
  // Direct check of the law: a sliding contact at the cohesive equilibrium.
  const MaterialTable t = test::paper_material(0.055, 0.7, 3e5);
  ContactKinematics k;
  k.en = Vec3::UnitX();
  k.deltan = 2.5e-5;
  k.reff = kR / 2;
  k.meff = mass() / 2;
  k.vn = 0;
  k.vtr = Vec3(0, 0.01, 0);
  Vec3 shear(0, 1e-3, 0);  // far beyond the limit
  const ContactForce f = HertzHistory::force(t.pp(0, 0), k, shear, 1e-8, true);
  const double fn_hertz = 4.0 / 3.0 * t.pp(0, 0).y_eff * std::sqrt(k.reff * k.deltan) * k.deltan;
  CHECK(f.fn == doctest::Approx(fn_hertz).epsilon(1e-14));
  CHECK(f.ft.norm() == doctest::Approx(0.7 * fn_hertz).epsilon(1e-12));
}
