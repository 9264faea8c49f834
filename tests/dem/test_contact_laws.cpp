// The contact-law slots beyond the default: the linear spring-dashpot against its analytic
// collision, the constant-torque rolling resistance against a sphere rolling to rest, and the
// one equilibrium-overlap balance for both normal laws.
#include "dem/contact/hertz_history_x4.hpp"
#include "dem/contact_law.hpp"
#include "dem/contact_model.hpp"
#include "dem/dem_system.hpp"
#include "dem/measure.hpp"
#include "dem/time_step.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <numbers>
#include <random>

using namespace softsand;
using namespace softsand::dem;

namespace {

constexpr double kR = 0.68e-3;

ContactLaw law(std::string_view normal, std::string_view rolling = "none") {
  ContactLaw l;
  l.normal = *slot_index(NormalSlots{}, normal);
  l.rolling = *slot_index(RollingSlots{}, rolling);
  return l;
}

// Relative difference (doctest::Approx adds an absolute scale of 1, too loose for seconds and metres).
double rel(double a, double b) { return std::abs(a / b - 1); }

double sphere_mass() { return 2650.0 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR; }

struct LinearImpact {
  double contact_time, restitution, energy_drift;
};

// Two equal spheres approaching head-on at 2 x 0.1 m/s, linear law.
LinearImpact linear_pair_impact(double e, double steps_per_contact) {
  const MaterialTable mt = test::paper_material(e, 0.7);
  const PairCoeffs& c = mt.pp(0, 0);
  const double meff = sphere_mass() / 2, reff = kR / 2;
  const double tc0 = LinearNormal::contact_time(c, reff, meff, 0.2);
  DemSettings st;
  st.contact = law("linear");
  st.dt = tc0 / steps_per_contact;
  DemSystem s(test::box_domain(0.005), mt, st);
  s.add_particle(0, 0, Vec3(-0.6801e-3, 0, 0), kR, Vec3(0.1, 0, 0));
  s.add_particle(1, 0, Vec3(0.6801e-3, 0, 0), kR, Vec3(-0.1, 0, 0));
  CollisionRecorder rec;
  auto overlap = [&] {
    const auto& p = s.particles();
    return p.radius[0] + p.radius[1] - (p.x[0] - p.x[1]).norm();
  };
  const double e0 = kinetic_energy(s).total();
  double drift = 0;
  rec.record(0, overlap());
  for (long k = 1; k <= static_cast<long>(3 * steps_per_contact); ++k) {
    s.step();
    rec.record(s.time(), overlap());
    drift = std::max(drift, std::abs(kinetic_energy(s).total() + elastic_energy(s) - e0) / e0);
  }
  const auto& p = s.particles();
  const std::size_t i0 = p.id[0] == 0 ? 0 : 1, i1 = 1 - i0;
  return {rec.contact_time(), (p.v[i1].x() - p.v[i0].x()) / 0.2, drift};
}

}  // namespace

TEST_CASE("contact law slots: names, defaults and the LIGGGHTS words") {
  const ContactLaw def;
  CHECK(describe(def) == "hertz tangential history cohesion sjkr rolling none");
  CHECK(slot_index(NormalSlots{}, "linear").has_value());
  CHECK_FALSE(slot_index(NormalSlots{}, "hooke").has_value());
  CHECK(describe(law("linear", "cdt")) == "linear tangential history cohesion sjkr rolling cdt");
}

TEST_CASE("linear spring-dashpot pair impact: contact time and restitution against the damped oscillator") {
  // Analytic: w0 = sqrt(kn/m*), zeta = -beta(e), t_c = pi / (w0 sqrt(1 - zeta^2)), e_out = e.
  for (double e : {1.0, 0.5, 0.055}) {
    const MaterialTable mt = test::paper_material(e, 0.7);
    const PairCoeffs& c = mt.pp(0, 0);
    const double meff = sphere_mass() / 2, reff = kR / 2;
    const double w0 = std::sqrt(LinearNormal::kn(c, reff) / meff), zeta = -c.beta;
    const double tc = std::numbers::pi / (w0 * std::sqrt(1 - zeta * zeta));
    const LinearImpact r = linear_pair_impact(e, 2000);
    MESSAGE("linear impact e = ", e, ": t_c ", r.contact_time, " s vs ", tc, " s (", r.contact_time / tc - 1,
            "), e_out ", r.restitution, " (", r.restitution / e - 1, "), energy drift ", r.energy_drift);
    CHECK(rel(r.contact_time, tc) < 1e-3);
    CHECK(rel(r.restitution, e) < 5e-3);
    if (e < 1) {  // the error is the integrator's, first order in dt for a velocity-dependent force
      const LinearImpact fine = linear_pair_impact(e, 4000);
      CHECK(rel(fine.restitution, e) < 0.6 * rel(r.restitution, e));
    }
    // The stiffness is the Hertz secant at 1% of R*: kn = (4/3) Y* R* sqrt(0.01).
    CHECK(rel(LinearNormal::kn(c, reff), 4.0 / 3.0 * c.y_eff * reff * 0.1) < 1e-14);
    if (e == 1.0) CHECK(r.energy_drift < 1e-5);  // kinetic + kn dn^2 / 2 conserved without damping
  }
  // The contact time of the linear law does not depend on the speed (Hertz's falls with it).
  const MaterialTable mt = test::paper_material(0.5, 0.7);
  CHECK(LinearNormal::contact_time(mt.pp(0, 0), kR / 2, 1e-6, 0.01) ==
        LinearNormal::contact_time(mt.pp(0, 0), kR / 2, 1e-6, 1.0));
  CHECK(HertzNormal::contact_time(mt.pp(0, 0), kR / 2, 1e-6, 0.01) >
        HertzNormal::contact_time(mt.pp(0, 0), kR / 2, 1e-6, 1.0));
}

TEST_CASE("rolling resistance cdt: a sphere rolling on a plane stops after v0 / ((5/7) mu_r g)") {
  const double mu_r = 0.2, v0 = 0.05, g = 9.81;
  auto roll = [&](std::string_view rolling, double mu_r_material, double t_end, double& t_stop, double& x_stop) {
    Material m;
    m.friction = 0.7;
    m.rolling_friction = mu_r_material;
    const MaterialTable mt({m});
    DemSettings st;
    st.contact = law("hertz", rolling);
    st.gravity = true;
    st.g = Vec3(0, 0, -g);
    st.dt = 0.05 * rayleigh_time(kR, m.density, m.young, m.poisson);
    DemSystem s(test::box_domain(0.05), mt, st);
    s.add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
    // Start at the static overlap under gravity, rolling without slipping (omega = v / R).
    const double w = sphere_mass() * g;
    const double dn = std::pow(w / (4.0 / 3.0 * mt.pw(0, 0).y_eff * std::sqrt(kR)), 2.0 / 3.0);
    s.add_particle(0, 0, Vec3(-0.04, 0, kR - dn), kR, Vec3(v0, 0, 0), Vec3(0, v0 / kR, 0));
    t_stop = -1;
    double prev_v = v0, prev_t = 0, prev_x = -0.04;
    while (s.time() < t_end) {
      s.step();
      const double v = s.particles().v[0].x(), x = s.particles().x[0].x();
      if (t_stop < 0 && v <= 0) {  // first zero crossing of the speed, interpolated
        const double f = prev_v / (prev_v - v);
        t_stop = prev_t + f * (s.time() - prev_t);
        x_stop = prev_x + f * (x - prev_x) + 0.04;
      }
      prev_v = v;
      prev_t = s.time();
      prev_x = x;
    }
    return s.particles().v[0].x();
  };
  const double a = 5.0 / 7.0 * mu_r * g;
  double t_stop = 0, x_stop = 0;
  const double v_end = roll("cdt", mu_r, 1.5 * v0 / a, t_stop, x_stop);
  MESSAGE("cdt rolling: stopped at t = ", t_stop, " s (analytic ", v0 / a, " s), after ", x_stop, " m (analytic ", v0 * v0 / (2 * a), " m)");
  CHECK(rel(t_stop, v0 / a) < 0.01);
  CHECK(rel(x_stop, v0 * v0 / (2 * a)) < 0.01);
  // At rest it chatters (the torque flips with the rolling direction) at a tiny speed.
  CHECK(std::abs(v_end) < 1e-3 * v0);
  // Without the rolling slot (or with mu_r = 0) the sphere keeps rolling.
  double t_free = 0, x_free = 0;
  CHECK(rel(roll("none", mu_r, 1.5 * v0 / a, t_free, x_free), v0) < 0.01);
  CHECK(t_free < 0);
  CHECK(rel(roll("cdt", 0.0, 1.5 * v0 / a, t_free, x_free), v0) < 0.01);
}

TEST_CASE("rolling resistance cdt between two grains: opposite torques, no torsion") {
  const MaterialTable mt = [] {
    Material m;
    m.rolling_friction = 0.1;
    return MaterialTable({m});
  }();
  const PairCoeffs& c = mt.pp(0, 0);
  const Vec3 en = Vec3::UnitX();
  const Vec3 t = CdtRolling::torque(c, en, kR / 2, 2.0, Vec3(5, 3, 0));  // torsion 5 rad/s ignored
  CHECK(t.x() == 0);
  CHECK(rel(t.y(), -0.1 * kR / 2 * 2.0) < 1e-14);
  CHECK(CdtRolling::torque(c, en, kR / 2, 2.0, Vec3(5, 0, 0)).norm() == 0);
  // In a system the partner gets the opposite torque: the total angular momentum about the
  // contact is only changed by the tangential forces (here none: no sliding).
  DemSettings st;
  st.contact = law("hertz", "cdt");
  st.dt = 1e-7;
  DemSystem s(test::box_domain(0.005), mt, st);
  s.add_particle(0, 0, Vec3(-0.6795e-3, 0, 0), kR, Vec3::Zero(), Vec3(0, 0, 10));
  s.add_particle(1, 0, Vec3(0.6795e-3, 0, 0), kR, Vec3::Zero(), Vec3(0, 0, -10));
  s.setup();
  const auto& p = s.particles();
  CHECK(p.torque[0].z() < 0);
  CHECK(rel(p.torque[0].z(), -p.torque[1].z()) < 1e-12);
}

TEST_CASE("equilibrium overlap: one balance for both normal laws") {
  const MaterialTable mt = test::paper_material(0.5, 0.7);
  PairCoeffs c = mt.pp(0, 0);
  // No cohesion, a load: Hertz (4/3) Y* sqrt(R*) d^1.5 = F, linear kn d = F.
  const double f = 1e-3;
  const double dh = *equilibrium_overlap(law("hertz"), c, kR, kR, f, kR);
  CHECK(rel(dh, std::pow(f / (4.0 / 3.0 * c.y_eff * std::sqrt(kR / 2)), 2.0 / 3.0)) < 1e-12);
  const double dl = *equilibrium_overlap(law("linear"), c, kR, kR, f, kR);
  CHECK(rel(dl, f / LinearNormal::kn(c, kR / 2)) < 1e-12);
  // A wall (rj = 0): R* = R.
  CHECK(rel(*equilibrium_overlap(law("hertz"), c, kR, 0, f, kR),
            std::pow(f / (4.0 / 3.0 * c.y_eff * std::sqrt(kR)), 2.0 / 3.0)) < 1e-12);
  // Cohesion without load: Hertz balances SJKR near (3 pi Ch / (2 Y*))^2 R* (the small-overlap
  // lens area 2 pi R* d); the exact lens is a little smaller, so the root is too.
  c.cohesion = 3e5;
  const double q = 3 * std::numbers::pi * c.cohesion / (2 * c.y_eff);
  const double dc = *equilibrium_overlap(law("hertz"), c, kR, kR, 0, 0.5 * kR);
  CHECK(dc < q * q * kR / 2);
  CHECK(dc > 0.9 * q * q * kR / 2);
  // The cohesion slot "none" removes the pull.
  ContactLaw none = law("hertz");
  none.cohesion = *slot_index(CohesionSlots{}, "none");
  CHECK(*equilibrium_overlap(none, c, kR, kR, 0, 0.5 * kR) < 1e-12 * kR);
}

TEST_CASE("a cohesion the linear law cannot balance is refused, a stiffer linear law accepts it") {
  DemSettings st;
  st.contact = law("linear");
  st.dt = 1e-7;
  // kn at 1% of R* is too soft for Ch = 3e5 Pa: the pull wins up to overlaps of R*/2.
  CHECK_THROWS_AS(DemSystem(test::box_domain(0.005), test::paper_material(0.5, 0.7, 3e5), st), InputError);
  MaterialTable stiff = test::paper_material(0.5, 0.7, 3e5);
  stiff.set_linear_reference_overlap(0.1);
  CHECK_NOTHROW(DemSystem(test::box_domain(0.005), stiff, st));
  // Hertz balances the same cohesion at 7.6% of R*.
  st.contact = law("hertz");
  CHECK_NOTHROW(DemSystem(test::box_domain(0.005), test::paper_material(0.5, 0.7, 3e5), st));
}

TEST_CASE("the time step follows the normal slot: the linear law's stiffness does not grow with the overlap") {
  const MaterialTable mt = test::paper_material(0.5, 0.7);
  TimeStepOptions o;
  o.contact = law("linear");
  o.overlap_ratio = 0.01;
  const double l1 = recommend_time_step(mt, kR, kR, o).limit;
  o.overlap_ratio = 0.1;
  CHECK(recommend_time_step(mt, kR, kR, o).limit == l1);
  o.contact = law("hertz");
  const double h1 = recommend_time_step(mt, kR, kR, o).limit;
  o.overlap_ratio = 0.01;
  CHECK(recommend_time_step(mt, kR, kR, o).limit > h1);
}

TEST_CASE("per-pair friction: a frictionless wall against frictional grains lets them slide without spin") {
  // A grain (type 0, mu 0.7) sliding at v0 without spin on a plane of material type 1 (mu 0.7
  // too): with the mixing rule (mean 0.7) friction spins it up to rolling at (5/7) v0; with
  // the pair (0, 1) frictionless it keeps v0 and no spin, while grain pairs keep 0.7.
  const double v0 = 0.1, g = 9.81;
  auto slide = [&](bool frictionless_wall, double& omega) {
    Material m;
    m.friction = 0.7;
    MaterialTable mt({m, m});
    if (frictionless_wall) mt.set_friction(0, 1, 0.0);
    CHECK(mt.pp(0, 0).friction == 0.7);
    DemSettings st;
    st.gravity = true;
    st.g = Vec3(0, 0, -g);
    st.dt = 0.05 * rayleigh_time(kR, m.density, m.young, m.poisson);
    DemSystem s(test::box_domain(0.05), mt, st);
    Wall w = Wall::plane(Vec3::Zero(), Vec3::UnitZ());
    w.material_type = 1;
    s.add_wall(w);
    const double dn = std::pow(sphere_mass() * g / (4.0 / 3.0 * mt.pw(0, 1).y_eff * std::sqrt(kR)), 2.0 / 3.0);
    s.add_particle(0, 0, Vec3(-0.04, 0, kR - dn), kR, Vec3(v0, 0, 0));
    while (s.time() < 0.05) s.step();  // sliding at mu = 0.7 ends after 2 v0 / (7 mu g) = 4 ms
    omega = s.particles().omega[0].y();
    return s.particles().v[0].x();
  };
  double w_mixed = 0, w_free = 0;
  const double v_mixed = slide(false, w_mixed);
  const double v_free = slide(true, w_free);
  MESSAGE("mixed friction: v = ", v_mixed, " m/s, omega R = ", w_mixed * kR, " m/s; frictionless wall: v = ", v_free,
          " m/s, omega = ", w_free, " rad/s");
  CHECK(rel(v_mixed, 5.0 / 7.0 * v0) < 0.01);
  CHECK(rel(w_mixed * kR, 5.0 / 7.0 * v0) < 0.01);
  CHECK(rel(v_free, v0) < 1e-9);
  CHECK(w_free == 0.0);
}

// The four-lane kernel of the pair pass (dem/contact/hertz_history_x4.hpp) against the slot
// functions on one contact at a time: sticking, sliding, frictionless and fresh contacts,
// unequal grains and two materials, with and without the history update. The two differ only
// in where the compiler fuses multiply-adds, so the agreement is round-off (1e-12 relative).
TEST_CASE("pair pass lanes: the default law on four contacts matches the slot functions") {
  if constexpr (!x4::kAvailable) return;
  Material a, b;
  b.young = 3e7;
  b.friction = 0.3;
  b.restitution = 0.5;
  MaterialTable mt({a, b});
  mt.set_cohesion_all(3e5);
  mt.set_friction(0, 1, 0.0);  // frictionless pair: no tangential force at all
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  int sliding = 0;
  for (int round = 0; round < 64; ++round) {
    for (bool update : {true, false}) {
      x4::Contacts c{};
      x4::Coeffs co{};
      struct One { Vec3 d, vr, wi, wj, s; double ri, rj, mi, mj; int ti, tj; } in[4];
      for (int l = 0; l < 4; ++l) {
        One& o = in[l];
        o.ri = 0.5e-3 * (1.5 + 0.5 * u(rng));
        o.rj = 0.5e-3 * (1.5 + 0.5 * u(rng));
        o.mi = 2650 * 4.18879 * o.ri * o.ri * o.ri;
        o.mj = 2650 * 4.18879 * o.rj * o.rj * o.rj;
        const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
        o.d = (o.ri + o.rj) * (1 - 0.05 * (0.5 + 0.5 * u(rng))) * dir;
        o.vr = 0.1 * Vec3(u(rng), u(rng), u(rng));
        o.wi = 50 * Vec3(u(rng), u(rng), u(rng));
        o.wj = 50 * Vec3(u(rng), u(rng), u(rng));
        // history from none (a fresh contact) to large (sliding)
        const double scale = (round % 4 == 0) ? 0.0 : 1e-6 * std::pow(10.0, (round % 4) - 1);
        o.s = scale * Vec3(u(rng), u(rng), u(rng));
        o.ti = (round + l) % 2;
        o.tj = (round / 2 + l) % 2;
        c.d0[l] = o.d.x(); c.d1[l] = o.d.y(); c.d2[l] = o.d.z(); c.r2[l] = o.d.squaredNorm();
        c.ri[l] = o.ri; c.rj[l] = o.rj; c.mi[l] = o.mi; c.mj[l] = o.mj;
        c.vr0[l] = o.vr.x(); c.vr1[l] = o.vr.y(); c.vr2[l] = o.vr.z();
        c.wi0[l] = o.wi.x(); c.wi1[l] = o.wi.y(); c.wi2[l] = o.wi.z();
        c.wj0[l] = o.wj.x(); c.wj1[l] = o.wj.y(); c.wj2[l] = o.wj.z();
        c.s0[l] = o.s.x(); c.s1[l] = o.s.y(); c.s2[l] = o.s.z();
        const PairCoeffs& pc = mt.pp(static_cast<std::size_t>(o.ti), static_cast<std::size_t>(o.tj));
        co.four_thirds_y_eff[l] = pc.four_thirds_y_eff; co.two_y_eff[l] = pc.two_y_eff;
        co.eight_g_eff[l] = pc.eight_g_eff; co.damp[l] = pc.damp; co.sqrt_st_over_sn[l] = pc.sqrt_st_over_sn;
        co.friction[l] = pc.friction; co.cohesion[l] = pc.cohesion;
      }
      const double dt = 4e-6;
      const x4::Results res = x4::hertz_history<true>(c, co, dt, update);
      for (int l = 0; l < 4; ++l) {
        const One& o = in[l];
        const PairCoeffs& pc = mt.pp(static_cast<std::size_t>(o.ti), static_cast<std::size_t>(o.tj));
        const double r = o.d.norm();
        ContactKinematics k;
        k.en = o.d / r;
        k.deltan = o.ri + o.rj - r;
        k.reff = o.ri * o.rj / (o.ri + o.rj);
        k.meff = o.mi * o.mj / (o.mi + o.mj);
        k.vn = o.vr.dot(k.en);
        const double cri = o.ri - 0.5 * k.deltan, crj = o.rj - 0.5 * k.deltan;
        k.vtr = (o.vr - k.vn * k.en) - (cri * o.wi + crj * o.wj).cross(k.en);
        Vec3 shear = o.s;
        const ContactForce cf = contact_force<HertzNormal, HistoryTangential>(pc, k, shear, dt, update);
        const double fn = cf.fn + SjkrCohesion::pair(pc.cohesion, r, 1 / r, o.ri, o.rj);
        const Vec3 f = fn * k.en + cf.ft, tor = k.en.cross(cf.ft);
        if (pc.friction > 0 && cf.ft.norm() > 0 && cf.ft.norm() >= pc.friction * std::abs(cf.fn) * (1 - 1e-12)) ++sliding;
        const Vec3 fl(res.f0[l], res.f1[l], res.f2[l]), tl(res.t0[l], res.t1[l], res.t2[l]);
        const Vec3 sl(res.s0[l], res.s1[l], res.s2[l]);
        const double fs = f.norm(), ts = std::max(cf.ft.norm(), 1e-300), ss = std::max(shear.norm(), 1e-300);
        worst = std::max({worst, (fl - f).norm() / fs, (tl - tor).norm() / std::max(ts, 1e-12 * fs),
                          (sl - shear).norm() / std::max(ss, 1e-18), std::abs(res.dn[l] - k.deltan) / k.deltan,
                          std::abs(res.cri[l] - cri) / cri});
        if (pc.friction == 0) {
          CHECK(tl.norm() == 0.0);
          CHECK(sl.norm() == 0.0);
        }
      }
    }
  }
  CHECK(sliding > 20);  // the sliding branch is exercised
  CHECK(worst < 1e-12);
  MESSAGE("largest relative difference " << worst << ", " << sliding << " sliding contacts");
}

TEST_SUITE_END();
