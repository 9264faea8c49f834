// `softsand verify`: the stability envelope (see verify.hpp).
//
// DEM scenes (the paper's grain, R = 0.68 mm, rho = 2650 kg/m^3, nu = 0.15, mu = 0.5):
//   pair: two spheres approaching at the impact speed (gap 1e-3 R), run for the approach
//         plus four Hertz contact times; compared with the same impact at a fine dt
//         (min(t_c/400, 0.02 t_R)): maximum overlap and (without cohesion) restitution.
//   pack: 27 spheres in a simple-cubic block at 1% overlap with random velocities of the
//         impact speed (fixed seed), run for 40 t_R (quick: 20 t_R); every run lasts at least three watchdog intervals.
// Energy: H = kinetic + Hertz elastic + cohesive potential (-Ch pi (R delta^2/2 - delta^3/12)
// per contact, the integral of the SJKR force for equal spheres); H must not grow (the
// tangential spring energy is not in H: a small tolerance). energy_gain = (max H over the
// last quarter of the run - H0) / (kinetic + elastic + |cohesive| at t = 0).
// A run is a silent failure when it is finite and not stopped but gained more than 10% of
// that energy scale, ejected particles, let an overlap beyond the watchdog limit (kWatchdogOverlap = 0.25 R)
// pass unseen, or (pair) was not stopped while its fine-dt reference was, unless
// the program would have refused its dt up front (pre_check "refused", check_time_step);
// those are listed as "inaccurate, refused up front" in the cause. A finite, bounded pair
// run more than 10% off its reference (and nothing worse) is flagged `inaccurate` only.
#include "apps/verify.hpp"

#include "apps/text_format.hpp"
#include "core/error.hpp"
#include "dem/dem_system.hpp"
#include "dem/measure.hpp"
#include "dem/time_step.hpp"
#include "lbm/fields.hpp"
#include "lbm/solver.hpp"
#include "lbm/stability.hpp"
#include "lbm/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>
#include <tuple>

namespace softsand::app::verify {

namespace {

constexpr double kR = 0.68e-3;
constexpr double kRho = 2650.0;
constexpr double kNu = 0.15;
constexpr double kWrong = 0.10;  // 10%: accuracy and energy-gain thresholds
// The envelope's own overlap watchdog, tighter than the library's default (0.4 R): a stiff pair
// impact that passes 0.25 R between two checks counts as a silent failure here.
constexpr double kWatchdogOverlap = 0.25;

// Numbers in the case names and causes: printf's %g.
std::string g(double v) { return fmt("%g", v); }

dem::MaterialTable material(double young, double e, double ch) {
  dem::Material m;
  m.density = kRho;
  m.young = young;
  m.poisson = kNu;
  m.restitution = e;
  m.friction = 0.5;
  dem::MaterialTable t({m});
  if (ch > 0) t.set_cohesion_all(ch);
  return t;
}

double sphere_mass() { return kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR; }
double ystar(double young) { return young / (2 * (1 - kNu * kNu)); }

// Cohesive potential of the touching pairs (equal radii R), J.
double cohesive_energy(const dem::DemSystem& s, double ch) {
  if (ch <= 0) return 0;
  double u = 0;
  for (const auto& r : s.pairs().rec)
    if (r.dn > 0) u -= ch * std::numbers::pi * (kR * r.dn * r.dn / 2 - r.dn * r.dn * r.dn / 12);
  return u;
}

double total_energy(const dem::DemSystem& s, double ch) {
  return dem::kinetic_energy(s).total() + dem::elastic_energy(s) + cohesive_energy(s, ch);
}

struct DemRun {
  bool stopped = false;
  int exit_code = 0;
  std::string cause;
  bool finite = true;
  double h0 = 0, scale = 0, h_late_max = -1e300;
  double max_overlap = 0, restitution = 0;
  bool separated = false;
  long steps = 0;
  std::size_t lost = 0;  // particles that left the domain
};

DemRun run_dem(const std::string& scene, const dem::MaterialTable& mat, double ch, double speed, double dt,
               double duration) {
  DemRun out;
  dem::DemSettings st;
  st.dt = dt;
  st.max_overlap_ratio = kWatchdogOverlap;
  dem::Domain d;
  d.lo = Vec3::Constant(-0.02);
  d.hi = Vec3::Constant(0.02);
  try {
    dem::DemSystem s(d, mat, st);
    if (scene == "pair") {
      const double x0 = kR * (1 + 0.5e-3);
      s.add_particle(0, 0, Vec3(-x0, 0, 0), kR, Vec3(0.5 * speed, 0, 0));
      s.add_particle(1, 0, Vec3(x0, 0, 0), kR, Vec3(-0.5 * speed, 0, 0));
    } else {
      const double a = 2 * kR * (1 - 0.005);
      std::uint64_t state = 12345;
      auto rnd = [&] {  // deterministic, in [-1, 1)
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return double(state >> 11) / double(1ULL << 52) - 1.0;
      };
      Index id = 0;
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
          for (int i = 0; i < 3; ++i) {
            Vec3 v(rnd(), rnd(), rnd());
            v *= speed / std::max(v.norm(), 1e-12);
            s.add_particle(id++, 0, Vec3((i - 1) * a, (j - 1) * a, (k - 1) * a), kR, v);
          }
    }
    s.setup();
    const double ke0 = dem::kinetic_energy(s).total(), el0 = dem::elastic_energy(s), uc0 = cohesive_energy(s, ch);
    out.h0 = ke0 + el0 + uc0;
    out.scale = ke0 + el0 + std::abs(uc0);
    // At least three watchdog intervals: the watchdog checks every watchdog_every steps only.
    const long nsteps = std::max<long>(3 * st.watchdog_every, static_cast<long>(std::ceil(duration / dt)));
    const long late = nsteps - nsteps / 4;
    auto pair_overlap = [&] {
      const auto& p = s.particles();
      if (p.size() != 2) return -1.0;  // a particle left the domain
      return p.radius[0] + p.radius[1] - (p.x[0] - p.x[1]).norm();
    };
    for (long k = 1; k <= nsteps; ++k) {
      s.step();
      out.steps = k;
      const double h = total_energy(s, ch);
      if (!std::isfinite(h)) out.finite = false;
      if (k >= late) out.h_late_max = std::max(out.h_late_max, h);
      if (scene == "pair") out.max_overlap = std::max(out.max_overlap, pair_overlap());
    }
    const auto& p = s.particles();
    out.lost = s.lost_particles().size();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!p.x[i].allFinite() || !p.v[i].allFinite()) out.finite = false;
    if (scene == "pair" && p.size() == 2) {
      const std::size_t i0 = p.id[0] == 0 ? 0 : 1, i1 = 1 - i0;
      out.restitution = (p.v[i1].x() - p.v[i0].x()) / speed;
      out.separated = pair_overlap() < 0;
    }
  } catch (const InstabilityError& e) {
    out.stopped = true;
    out.exit_code = 3;
    out.cause = e.what();
  } catch (const InputError& e) {
    out.stopped = true;
    out.exit_code = 2;
    out.cause = e.what();
  }
  return out;
}

struct PairRef {
  DemRun run;
  double dt;
};

const PairRef& pair_reference(double young, double e, double ch, double speed) {
  static std::map<std::tuple<double, double, double, double>, PairRef> cache;
  const auto key = std::make_tuple(young, e, ch, speed);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const double tc = dem::hertz_contact_time(kR / 2, sphere_mass() / 2, ystar(young), speed);
  const double tr = dem::rayleigh_time(kR, kRho, young, kNu);
  const double dt = std::min(tc / 400, 0.02 * tr);
  const double duration = 1e-3 * kR / speed + 4 * tc;
  PairRef ref{run_dem("pair", material(young, e, ch), ch, speed, dt, duration), dt};
  return cache.emplace(key, ref).first->second;
}

}  // namespace

StabilityCase dem_case(const std::string& scene, double young, double restitution, double ch, double speed,
                       double dt_fraction, bool quick) {
  StabilityCase c;
  const dem::MaterialTable mat = material(young, restitution, ch);
  const double tr = dem::rayleigh_time(kR, kRho, young, kNu);
  dem::TimeStepOptions opt;
  opt.impact_speed = speed;
  const dem::TimeStepReport rep = dem::recommend_time_step(mat, kR, kR, opt);
  const double dt = dt_fraction > 0 ? dt_fraction * tr : rep.recommended;
  c.name = "dem " + scene + " Y=" + g(young) + " e=" + g(restitution) + " Ch=" + g(ch) + " v=" + g(speed) +
           " dt=" + (dt_fraction > 0 ? g(dt_fraction) + "tR" : "auto(" + g(dt / tr) + "tR)");
  c.params = {{"young", young}, {"restitution", restitution}, {"ch", ch}, {"speed", speed},
              {"dt", dt},       {"dt_over_rayleigh", dt / tr}, {"auto_dt", dt_fraction > 0 ? 0.0 : 1.0}};
  try {
    const std::string w = dem::check_time_step(dt, rep);
    c.pre_check = w.empty() ? "ok" : "warning";
  } catch (const InputError&) {
    c.pre_check = "refused";
  }
  const double tc = dem::hertz_contact_time(kR / 2, sphere_mass() / 2, ystar(young), speed);
  const double duration = scene == "pair" ? 1e-3 * kR / speed + 4 * tc : (quick ? 20 : 40) * tr;
  const DemRun r = run_dem(scene, mat, ch, speed, dt, duration);
  if (r.stopped) {
    c.outcome = "stopped";
    c.exit_code = r.exit_code;
    c.cause = r.cause;
    return c;
  }
  c.outcome = "stable";
  c.exit_code = 0;
  c.energy_gain = r.scale > 0 ? (r.h_late_max - r.h0) / r.scale : 0;
  std::vector<std::string> wrong;
  std::string inaccurate;  // finite, bounded, but more than 10% off the fine-dt reference
  if (!r.finite) wrong.push_back("non-finite values");
  // At the impact speed no particle can reach the walls of the 40 mm box within the run:
  // a lost particle was ejected by a blow-up the watchdog did not stop.
  if (r.lost > 0 && speed * duration < 0.015)
    wrong.push_back(std::to_string(r.lost) + " particle(s) ejected from the 40 mm box (deleted as lost, run not stopped)");
  if (!(c.energy_gain <= kWrong)) wrong.push_back("energy gained: " + g(100 * c.energy_gain) + "% of the initial energy");
  std::ostringstream summary;
  summary << r.steps << " steps, energy change " << g(100 * c.energy_gain) << "%";
  if (scene == "pair") {
    summary << ", max overlap " << g(r.max_overlap / kR) << " R";
    if (r.max_overlap > kWatchdogOverlap * kR)
      wrong.push_back("the overlap reached " + g(r.max_overlap / kR) + " R, above the watchdog limit " +
                      g(kWatchdogOverlap) + " R, between two watchdog checks");
    const PairRef& ref = pair_reference(young, restitution, ch, speed);
    if (ref.run.stopped) {
      wrong.push_back("the fine-dt reference (dt = " + g(ref.dt) + " s) was stopped by the watchdog, this run was not: " +
                      ref.run.cause.substr(0, 160));
    } else {
      double acc = std::abs(r.max_overlap / ref.run.max_overlap - 1);
      summary << ", max overlap " << g(r.max_overlap) << " m (ref " << g(ref.run.max_overlap) << ")";
      if (ch == 0) {
        acc = std::max(acc, std::abs(r.restitution - ref.run.restitution) / std::max(ref.run.restitution, 0.05));
        summary << ", restitution " << g(r.restitution) << " (ref " << g(ref.run.restitution) << ")";
      }
      c.accuracy = acc;
      if (!(acc <= kWrong)) inaccurate = "off the fine-dt reference by " + g(100 * acc) + "%";
    }
  }
  c.cause = summary.str();
  if (!inaccurate.empty()) {
    c.inaccurate = true;
    c.cause = "inaccurate (" + inaccurate + ")" +
              (c.pre_check == "refused" ? std::string(", refused up front by check_time_step") : std::string()) +
              " | " + c.cause;
  }
  if (!wrong.empty()) {
    std::string why;
    for (const auto& w : wrong) why += (why.empty() ? "" : "; ") + w;
    if (c.pre_check == "refused") {
      c.cause = "inaccurate, not caught by the watchdog, but refused up front by check_time_step (dt above the "
                "stability limit " + g(rep.limit) + " s): " + why + " | " + c.cause;
    } else {
      c.silent_failure = true;
      c.silent_reason = why;
    }
  }
  return c;
}

std::vector<StabilityCase> stability_dem(bool quick) {
  std::vector<StabilityCase> out;
  const std::vector<double> ys = quick ? std::vector<double>{1e6, 1e7, 1e8, 1e10} : std::vector<double>{1e6, 1e7, 1e8, 1e9, 1e10};
  const std::vector<double> es = {0.01, 0.055, 0.5, 1.0};
  const std::vector<double> chs = {0, 3e5, 3e7};
  const std::vector<double> vs = quick ? std::vector<double>{0.1, 10} : std::vector<double>{0.1, 1, 10};
  const std::vector<double> dts =
      quick ? std::vector<double>{0.05, 0.2, 1.0, -1} : std::vector<double>{0.05, 0.1, 0.2, 0.3, 0.5, 1.0, -1};
  for (double y : ys)
    for (double e : es)
      for (double ch : chs)
        for (double v : vs)
          for (double f : dts) out.push_back(dem_case("pair", y, e, ch, v, f, quick));
  const std::vector<double> pys = quick ? std::vector<double>{1e6, 1e7, 1e10} : ys;
  const std::vector<double> pch = quick ? std::vector<double>{3e5, 3e7} : chs;
  const std::vector<double> pvs = quick ? std::vector<double>{0.1} : std::vector<double>{0.1, 1};
  for (double y : pys)
    for (double e : es)
      for (double ch : pch)
        for (double v : pvs)
          for (double f : dts) out.push_back(dem_case("pack", y, e, ch, v, f, quick));
  return out;
}

StabilityCase lbm_case(lbm::CollisionKind kind, double tau, double mach, bool quick) {
  StabilityCase c;
  const int N = quick ? 16 : 24;
  const int steps = quick ? 500 : 2000;
  const double u0 = mach * std::sqrt(lbm::cs2);
  {
    char b[160];
    std::snprintf(b, sizeof b, "lbm taylor-green-3d %d^3 %s tau=%.6g Ma=%g", N, lbm::to_string(kind), tau, mach);
    c.name = b;
  }
  c.params = {{"tau", tau}, {"mach", mach}, {"u0_lattice", u0}, {"N", double(N)}, {"steps", double(steps)}};
  // The pre-run check as `softsand check` would do it (SI: dx = 0.1 mm, water).
  try {
    const auto units = lbm::LbmUnits::from_tau(1e-4, tau, 1e-6, 1000.0);
    lbm::StabilityInput in;
    in.collision = kind;
    in.max_velocity = u0 * units.lattice_speed();
    const auto rep = lbm::assess_stability(units, in);
    c.pre_check = rep.has(lbm::Severity::fatal) || rep.has(lbm::Severity::error) ? "refused"
                  : rep.has(lbm::Severity::warning)                                ? "warning"
                                                                                   : "ok";
  } catch (const InputError&) {
    c.pre_check = "refused";
  }
  try {
    lbm::Lattice lat({N, N, N});
    const double k = 2.0 * std::numbers::pi / N;
    lat.set_equilibrium([](int, int, int) { return 1.0; },
                        [&](int i, int j, int l) {
                          const double x = k * (i + 0.5), y = k * (j + 0.5), z = k * (l + 0.5);
                          return std::array<double, 3>{u0 * std::sin(x) * std::cos(y) * std::cos(z),
                                                       -u0 * std::cos(x) * std::sin(y) * std::cos(z), 0.0};
                        });
    lbm::Solver s(lat, {kind, tau, 3.0 / 16.0}, {0, 0, 0}, {50, 0.5, 0.4});
    auto energy = [&](double* umax, bool* finite) {
      const auto m = lbm::lattice_moments(lat, {0, 0, 0});
      double e = 0;
      *umax = 0;
      *finite = true;
      for (std::size_t q = 0; q < m.ux.size(); ++q) {
        const double u2 = m.ux[q] * m.ux[q] + m.uy[q] * m.uy[q] + m.uz[q] * m.uz[q];
        if (!std::isfinite(u2) || !std::isfinite(m.rho[q])) *finite = false;
        e += 0.5 * m.rho[q] * u2;
        *umax = std::max(*umax, std::sqrt(u2));
      }
      return e;
    };
    double umax = 0;
    bool finite = true;
    const double e0 = energy(&umax, &finite);
    double emax = e0;
    for (int done = 0; done < steps; done += 50) {
      s.run(50);
      bool f = true;
      emax = std::max(emax, energy(&umax, &f));
      finite = finite && f;
    }
    c.outcome = "stable";
    c.exit_code = 0;
    c.energy_gain = emax / e0 - 1;
    std::ostringstream sum;
    sum << steps << " steps, max E/E0 = " << g(emax / e0) << ", final max|u|/u0 = " << g(umax / u0);
    c.cause = sum.str();
    std::vector<std::string> wrong;
    if (!finite) wrong.push_back("non-finite moments");
    if (!(c.energy_gain <= 0.01)) wrong.push_back("kinetic energy grew by " + g(100 * c.energy_gain) + "%");
    if (!(umax <= 1.5 * u0)) wrong.push_back("speed grew to " + g(umax / u0) + " u0");
    if (!wrong.empty()) {
      std::string why;
      for (const auto& w : wrong) why += (why.empty() ? "" : "; ") + w;
      if (c.pre_check == "refused") {
        // A user never gets this far: the stability report refuses the run (exit code 2).
        // It was run anyway to probe the watchdog, which alone would have missed it.
        c.outcome = "stopped";
        c.exit_code = 2;
        c.cause = "refused by the stability pre-check before any step; run anyway, the watchdog alone missed: " + why;
      } else {
        c.silent_failure = true;
        c.silent_reason = why;
      }
    }
  } catch (const InstabilityError& e) {
    c.outcome = "stopped";
    c.exit_code = 3;
    c.cause = e.what();
  } catch (const InputError& e) {
    c.outcome = "stopped";
    c.exit_code = 2;
    c.cause = e.what();
  }
  return c;
}

std::vector<StabilityCase> stability_lbm(bool quick) {
  std::vector<StabilityCase> out;
  const std::vector<double> taus = quick ? std::vector<double>{0.5, 0.5 + 1e-5, 0.5 + 1e-3, 0.51, 0.6, 2.0}
                                         : std::vector<double>{0.5, 0.5 + 1e-5, 0.5 + 1e-4, 0.5 + 1e-3, 0.51, 0.6, 1.0, 2.0};
  const std::vector<double> machs = quick ? std::vector<double>{0.05, 0.1, 0.3} : std::vector<double>{0.05, 0.1, 0.2, 0.3};
  for (const lbm::CollisionInfo& op : lbm::collision_table)
    for (double tau : taus)
      for (double ma : machs) {
        if (tau == 0.5 && ma != machs.front()) continue;  // refused at construction: once per operator
        out.push_back(lbm_case(op.kind, tau, ma, quick));
      }
  return out;
}

}  // namespace softsand::app::verify
