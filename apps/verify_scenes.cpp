// `softsand verify`'s benchmark scenes against analytic references: Hertz impact, the
// cohesive pair, Poiseuille (BGK, TRT) and Taylor-Green (see verify.hpp). The stability
// envelope is verify_stability.cpp, the coupled studies verify_coupled_studies.cpp.
#include "apps/verify.hpp"

#include "apps/studies/collision_recorder.hpp"
#include "apps/studies/taylor_green.hpp"
#include "core/error.hpp"
#include "dem/contact_model.hpp"
#include "dem/dem_system.hpp"
#include "dem/time_step.hpp"
#include "lbm/fields.hpp"
#include "lbm/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace softsand::app::verify {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kR = 0.68e-3;   // the paper's grain radius, m
constexpr double kRho = 2650.0;  // kg/m^3

dem::MaterialTable material(double young, double e, double mu, double ch) {
  dem::Material m;
  m.young = young;
  m.restitution = e;
  m.friction = mu;
  dem::MaterialTable t({m});
  if (ch > 0) t.set_cohesion_all(ch);
  return t;
}

dem::Domain box(double half) {
  dem::Domain d;
  d.lo = Vec3::Constant(-half);
  d.hi = Vec3::Constant(half);
  return d;
}

double sphere_mass(double r) { return kRho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }
double ystar(double young, double nu = 0.15) { return young / (2 * (1 - nu * nu)); }

using dem::CollisionRecorder;

struct ImpactOut {
  double contact_time = -1, max_overlap = 0, restitution = 0;
  long steps = 0;
  double wall_s = 0;
};

// Two spheres of the paper's size approaching at +-v/2 along x, gap 2e-7 m.
ImpactOut pair_impact(double e, double v_rel, double dt) {
  dem::DemSettings st;
  st.dt = dt;
  dem::DemSystem s(box(0.005), material(1e7, e, 0.7, 0), st);
  const double x0 = kR + 1e-7;
  s.add_particle(0, 0, Vec3(-x0, 0, 0), kR, Vec3(0.5 * v_rel, 0, 0));
  s.add_particle(1, 0, Vec3(x0, 0, 0), kR, Vec3(-0.5 * v_rel, 0, 0));
  const double tc = dem::hertz_contact_time(kR / 2, sphere_mass(kR) / 2, ystar(1e7), v_rel);
  const long max_steps = static_cast<long>(std::ceil((2e-7 / v_rel + 3 * tc) / dt)) + 10;
  CollisionRecorder rec;
  auto overlap = [&] {
    const auto& p = s.particles();
    return p.radius[0] + p.radius[1] - (p.x[0] - p.x[1]).norm();
  };
  const auto t0 = Clock::now();
  rec.record(0, overlap());
  long k = 0;
  for (; k < max_steps; ++k) {
    s.step();
    rec.record(s.time(), overlap());
    if (rec.t_out >= 0 && k > 0) {
      s.step();  // one more step: the velocities after the last contact force
      ++k;
      break;
    }
  }
  ImpactOut out;
  out.wall_s = seconds_since(t0);
  out.steps = k;
  const auto& p = s.particles();
  const std::size_t i0 = p.id[0] == 0 ? 0 : 1, i1 = 1 - i0;
  out.contact_time = rec.t_out >= 0 ? rec.t_out - rec.t_in : -1;
  out.max_overlap = rec.max_d;
  out.restitution = (p.v[i1].x() - p.v[i0].x()) / v_rel;
  return out;
}

void fit_order(Benchmark& b) { b.observed_order = observed_order(b.runs, b.parameter == "resolution"); }

// --- LBM helpers (as tests/lbm) -----------------------------------------------------------

// Runs until the velocity profile changes by less than tol (relative) over `chunk` steps.
long run_to_steady(lbm::Solver& s, double tol, int chunk, long max_steps) {
  std::vector<double> prev;
  long done = 0;
  for (; done < max_steps; done += chunk) {
    s.run(chunk);
    const auto m = lbm::lattice_moments(s.lattice(), s.body_force());
    double umax = 0, diff = 0;
    for (std::size_t c = 0; c < m.ux.size(); ++c) {
      umax = std::max(umax, std::abs(m.ux[c]));
      if (!prev.empty()) diff = std::max(diff, std::abs(m.ux[c] - prev[c]));
    }
    if (!prev.empty() && diff <= tol * umax) return done + chunk;
    prev = m.ux;
  }
  throw InstabilityError("verify: Poiseuille did not reach a steady state within " + std::to_string(max_steps) +
                         " steps");
}


}  // namespace

Benchmark hertz_impact(bool quick) {
  Benchmark b;
  b.name = "hertz_impact";
  b.parameter = "dt";
  b.expected_order = 2.0;
  const double v = 0.2, reff = kR / 2, meff = sphere_mass(kR) / 2, ys = ystar(1e7);
  const double tc = dem::hertz_contact_time(reff, meff, ys, v), dmax = dem::hertz_max_overlap(reff, meff, ys, v);
  {
    std::ostringstream r;
    r << "Hertz theory, undamped (e = 1) normal sphere-sphere impact, R = 0.68 mm, Y = 1e7 Pa, nu = 0.15, "
         "relative speed 0.2 m/s: contact time "
      << tc << " s, max overlap " << dmax << " m, restitution 1; error = max of the three relative errors";
    b.reference = r.str();
  }
  std::vector<int> per_contact = quick ? std::vector<int>{10, 20, 40, 80, 160, 320} : std::vector<int>{10, 20, 40, 80, 160, 320, 640, 1280};
  for (int n : per_contact) {
    const double dt = tc / n;
    // A two-sphere impact takes microseconds: the wall time is the best of 5 repeats.
    ImpactOut o = pair_impact(1.0, v, dt);
    for (int rep = 1; rep < 5; ++rep) o.wall_s = std::min(o.wall_s, pair_impact(1.0, v, dt).wall_s);
    RunResult r;
    r.h = dt;
    const double et = o.contact_time > 0 ? std::abs(o.contact_time / tc - 1) : 1.0;
    const double ed = std::abs(o.max_overlap / dmax - 1), ee = std::abs(o.restitution - 1);
    r.error = std::max({et, ed, ee});
    r.wall_s = o.wall_s;
    r.steps = double(o.steps);
    r.extra = {{"steps_per_contact", double(n)}, {"contact_time_error", et}, {"max_overlap_error", ed},
               {"restitution_error", ee}};
    b.runs.push_back(r);
  }
  fit_order(b);
  // Model check: restitution of the damped law (beta from e, derived for a linear spring)
  // against the input e, at the finest dt (not a convergence quantity).
  std::ostringstream note;
  note << "damped model check at dt = t_c/" << per_contact.back() << ":";
  for (double e : {0.055, 0.5, 0.9}) {
    const ImpactOut o = pair_impact(e, v, tc / per_contact.back());
    note << " e_in " << e << " -> e_out " << o.restitution << " (" << 100 * (o.restitution / e - 1) << "%);";
  }
  b.note = note.str();
  return b;
}

Benchmark cohesive_pair(bool quick) {
  Benchmark b;
  b.name = "cohesive_pair";
  b.parameter = "dt";
  const double ch = 3e5;
  // Root of 4/3 Y* sqrt(R/2) delta^(3/2) = Ch A(2R - delta): the default law's balance.
  const double dref = *dem::equilibrium_overlap(dem::ContactLaw{}, material(1e7, 0.055, 0.7, ch).pp(0, 0), kR, kR, 0, 0.5 * kR);
  {
    std::ostringstream r;
    r << "analytic root of 4/3 Y* sqrt(R*) delta^1.5 = Ch A (Ch = 3e5 Pa, R = 0.68 mm, Y = 1e7 Pa, e = 0.055): "
         "equilibrium overlap "
      << dref << " m; run 4 ms from rest at overlap 1 um";
    b.reference = r.str();
  }
  b.note = "the static force balance does not depend on dt: no order is expected, the error is the residual of "
           "settling (round-off once settled)";
  const double tr = dem::rayleigh_time(kR, kRho, 1e7, 0.15);
  std::vector<double> fr = quick ? std::vector<double>{0.05, 0.1, 0.2} : std::vector<double>{0.025, 0.05, 0.1, 0.2};
  for (double frac : fr) {
    dem::DemSettings st;
    st.dt = frac * tr;
    dem::DemSystem s(box(0.005), material(1e7, 0.055, 0.7, ch), st);
    s.add_particle(0, 0, Vec3(-0.6795e-3, 0, 0), kR);
    s.add_particle(1, 0, Vec3(0.6795e-3, 0, 0), kR);
    const long steps = static_cast<long>(std::ceil(4e-3 / st.dt));
    const auto t0 = Clock::now();
    s.run(steps);
    RunResult r;
    r.wall_s = seconds_since(t0);
    r.h = st.dt;
    r.steps = double(steps);
    const auto& p = s.particles();
    const double delta = 2 * kR - (p.x[0] - p.x[1]).norm();
    r.error = std::abs(delta / dref - 1);
    r.extra = {{"dt_over_rayleigh", frac}, {"overlap", delta}};
    b.runs.push_back(r);
  }
  return b;
}

Benchmark poiseuille(bool trt, bool quick, lbm::Precision precision) {
  Benchmark b;
  b.name = trt ? "poiseuille_trt" : "poiseuille_bgk";
  b.parameter = "resolution";
  const lbm::CollisionParams p{trt ? lbm::CollisionKind::trt : lbm::CollisionKind::bgk, 0.9, 3.0 / 16.0};
  b.reference = std::string("analytic parabola u = F/(2 nu) y (H - y), body-force channel 1 x H x 1 between half-way "
                            "bounce-back plates, tau = 0.9, u_max = 0.02 (lattice), ") +
                (trt ? "TRT Lambda = 3/16" : "BGK") + "; error = relative L2 of u over the section at steady state";
  if (trt) {
    b.note = "TRT with Lambda = 3/16 is exact for Poiseuille flow: the error is round-off at every H, no order is "
             "fitted to round-off";
  } else {
    b.expected_order = 2.0;
  }
  std::vector<int> hs = quick ? std::vector<int>{8, 16, 32, 64} : std::vector<int>{8, 16, 32, 64, 128};
  for (int H : hs) {
    lbm::Lattice lat({1, H, 1}, {0, precision});
    const lbm::Flag wall = lat.add_boundary({"plates", lbm::BoundaryKind::no_slip});
    lat.set_face(lbm::Face::y_min, wall);
    lat.set_face(lbm::Face::y_max, wall);
    const double nu = (p.tau - 0.5) / 3.0, umax = 0.02;
    const double F = 8.0 * nu * umax / (double(H) * H);
    lbm::Solver s(lat, p, {F, 0, 0});
    const auto t0 = Clock::now();
    const long steps = run_to_steady(s, 1e-13, 200, 2000000);
    RunResult r;
    r.wall_s = seconds_since(t0);
    r.h = H;
    r.steps = double(steps);
    const auto m = lbm::lattice_moments(lat, s.body_force());
    double e = 0, n = 0;
    for (int j = 0; j < H; ++j) {
      const double ref = F / (2.0 * nu) * (j + 0.5) * (H - 0.5 - j);
      e += (m.ux[std::size_t(j)] - ref) * (m.ux[std::size_t(j)] - ref);
      n += ref * ref;
    }
    r.error = std::sqrt(e / n);
    r.extra = {{"cell_updates_per_s", double(steps) * H / std::max(r.wall_s, 1e-9)}};
    b.runs.push_back(r);
  }
  if (!trt) fit_order(b);
  if (precision == lbm::Precision::single_precision)
    b.note += std::string(b.note.empty() ? "" : "; ") +
              "populations stored in single precision: the approach to the steady state stalls once a step's "
              "change of a population is below half a float ulp of its stored deviation, so the error has a floor "
              "that grows with the relaxation time H^2/nu (measured 1e-6 at H = 8 to 1.5e-4 at H = 128): the BGK "
              "order holds to H = 32 and is lost above (lbm/README.md)";
  return b;
}

Benchmark taylor_green(bool quick, lbm::Precision precision) {
  Benchmark b;
  b.name = "taylor_green";
  b.parameter = "resolution";
  b.expected_order = 2.0;
  b.reference = "analytic decay rate of the 2-D Taylor-Green vortex, E ~ exp(-4 nu k^2 t), N x N x 1 periodic, BGK "
                "tau = 0.8, u0 = 0.01; error = |nu_measured / nu - 1| over one e-folding time";
  std::vector<int> ns = quick ? std::vector<int>{16, 32, 64, 128} : std::vector<int>{16, 32, 64, 128, 256};
  const lbm::CollisionParams p{lbm::CollisionKind::bgk, 0.8, 3.0 / 16.0};
  for (int N : ns) {
    const double nu = (p.tau - 0.5) / 3.0;
    const auto t0 = Clock::now();
    const lbm::TaylorGreenDecay d = lbm::measure_taylor_green_decay(p, N, 0.01, precision);
    RunResult r;
    r.wall_s = seconds_since(t0);
    r.h = N;
    r.steps = double(d.steps);
    const double nu_m = d.viscosity;
    r.error = std::abs(nu_m / nu - 1);
    r.extra = {{"cell_updates_per_s", r.steps * N * N / std::max(r.wall_s, 1e-9)}};
    b.runs.push_back(r);
  }
  // Above N = 64 the error meets a floor of ~3e-5 (start-up transient and O(Ma^2)
  // compressibility; the signed error changes sign near N = 128): the order is fitted
  // over N <= 64.
  std::vector<RunResult> fit;
  for (const auto& r : b.runs)
    if (r.h <= 64) fit.push_back(r);
  b.observed_order = observed_order(fit, true);
  b.note = "order fitted over N <= 64; above, the error reaches a floor of ~3e-5 (start-up transient, O(Ma^2))";
  return b;
}

}  // namespace softsand::app::verify
