// `softsand verify`: benchmarks (error against wall time) and the output of the suite.
// The stability envelope is in verify_stability.cpp. See verify.hpp.
#include "apps/verify.hpp"

#include "apps/plot.hpp"
#include "apps/text_format.hpp"
#include "coupling/ten_cate_reference.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/json_output.hpp"
#include "dem/contact_model.hpp"
#include "dem/collision_recorder.hpp"
#include "dem/dem_system.hpp"
#include "dem/time_step.hpp"
#include "lbm/fields.hpp"
#include "lbm/solver.hpp"
#include "lbm/taylor_green.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace softsand::app {
namespace verify {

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

std::optional<double> observed_order(const std::vector<RunResult>& runs, bool resolution, double floor) {
  std::vector<double> lx, ly;
  for (const auto& r : runs)
    if (r.error > floor && std::isfinite(r.error) && r.h > 0) {
      lx.push_back(std::log(resolution ? 1.0 / r.h : r.h));
      ly.push_back(std::log(r.error));
    }
  if (lx.size() < 2) return std::nullopt;
  const double n = double(lx.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) mx += lx[i] / n, my += ly[i] / n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) sxy += (lx[i] - mx) * (ly[i] - my), sxx += (lx[i] - mx) * (lx[i] - mx);
  if (sxx <= 0) return std::nullopt;
  return sxy / sxx;
}

bool order_ok(const Benchmark& b) {
  if (!b.expected_order) return true;
  return b.observed_order && std::abs(*b.observed_order - *b.expected_order) <= 0.3 * *b.expected_order;
}

bool benchmark_ok(const Benchmark& b) {
  if (!order_ok(b)) return false;
  if (!b.max_error) return true;
  if (b.runs.empty()) return false;
  const double e = b.runs.back().error;
  return std::isfinite(e) && e <= *b.max_error;
}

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

Benchmark poiseuille(bool trt, bool quick) {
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
    lbm::Lattice lat({1, H, 1});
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
  return b;
}

Benchmark taylor_green(bool quick) {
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
    const lbm::TaylorGreenDecay d = lbm::measure_taylor_green_decay(p, N);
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

}  // namespace verify

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json opt_num(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string csv_quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += "\"\"";
    else if (c == '\n') o += ' ';
    else o += c;
  }
  return o + "\"";
}

// Numbers in verify's tables, CSV files and messages: six significant digits.
std::string fmtg(double v) { return fmt("%.6g", v); }

double extra_of(const verify::RunResult& r, const std::string& key) {
  for (const auto& kv : r.extra)
    if (kv.first == key) return kv.second;
  return NAN;
}

// What output_benchmark writes besides verify.json and the console table (the coupled drag
// study writes one table, CSV and plot for all its solid fractions instead).
struct OutputParts {
  bool md = true, csv = true, png = true;
};

void output_benchmark(const fs::path& dir, const verify::Benchmark& b, json& doc, std::string& md,
                      OutputParts parts = {}) {
  if (parts.md) {
    std::ostringstream m;
    m << "\n### " << b.name << "\n\n" << b.reference << ".\n\nExpected order: "
      << (b.expected_order ? fmtg(*b.expected_order) : std::string("none")) << "; observed: "
      << (b.observed_order ? fmtg(*b.observed_order) : std::string("none")) << (b.note.empty() ? "" : " (" + b.note + ")")
      << ".";
    if (b.max_error)
      m << " Pass: error of the finest run below " << fmtg(*b.max_error) << " ("
        << (verify::benchmark_ok(b) ? "passed" : "FAILED") << ").";
    m << "\n\n| " << b.parameter << " | error | wall time (s) | steps | steps/s |";
    for (const auto& k : b.show) m << ' ' << k << " |";
    m << "\n|---|---|---|---|---|";
    for (std::size_t i = 0; i < b.show.size(); ++i) m << "---|";
    m << '\n';
    for (const auto& r : b.runs) {
      m << "| " << fmtg(r.h) << " | " << fmtg(r.error) << " | " << fmtg(r.wall_s) << " | " << fmtg(r.steps) << " | "
        << fmtg(r.steps / std::max(r.wall_s, 1e-9)) << " |";
      for (const auto& k : b.show) m << ' ' << fmtg(extra_of(r, k)) << " |";
      m << '\n';
    }
    md += m.str();
  }
  // Table.
  std::ostringstream csv;
  csv << b.parameter << ",error,wall_s,steps,steps_per_s";
  if (!b.runs.empty())
    for (const auto& [k, v] : b.runs.front().extra) csv << ',' << k;
  csv << '\n';
  std::printf("\n%s  (%s)\n  %-12s %-12s %-10s %-10s %-12s\n", b.name.c_str(), b.reference.c_str(), b.parameter.c_str(),
              "error", "wall_s", "steps", "steps/s");
  json runs = json::array();
  for (const auto& r : b.runs) {
    const double sps = r.steps / std::max(r.wall_s, 1e-9);
    csv << fmtg(r.h) << ',' << fmtg(r.error) << ',' << fmtg(r.wall_s) << ',' << fmtg(r.steps) << ',' << fmtg(sps);
    for (const auto& kv : r.extra) csv << ',' << fmtg(kv.second);
    csv << '\n';
    std::printf("  %-12.4g %-12.4g %-10.4g %-10.0f %-12.4g\n", r.h, r.error, r.wall_s, r.steps, sps);
    json jr;
    jr[b.parameter] = num(r.h);
    jr["error"] = num(r.error);
    jr["wall_s"] = num(r.wall_s);
    jr["steps"] = num(r.steps);
    jr["steps_per_s"] = num(sps);
    for (const auto& kv : r.extra) jr[kv.first] = num(kv.second);
    runs.push_back(jr);
  }
  std::printf("  expected order %s, observed %s%s%s\n",
              b.expected_order ? fmtg(*b.expected_order).c_str() : "none",
              b.observed_order ? fmtg(*b.observed_order).c_str() : "none", b.note.empty() ? "" : "; ", b.note.c_str());
  if (parts.csv) write_file_atomic(dir / (b.name + ".csv"), csv.str());
  // Plot: error against wall time.
  app::PlotSpec spec;
  spec.title = b.name + ": error against wall time";
  spec.xlabel = "wall time (s)";
  spec.ylabel = "relative error (-)";
  spec.logx = spec.logy = true;
  app::PlotSeries s;
  s.title = b.name + " (" + b.parameter + " varied)";
  s.style = "linespoints";
  for (const auto& r : b.runs)
    if (r.error > 0 && r.wall_s > 0) s.x.push_back(r.wall_s), s.y.push_back(r.error);
  spec.series.push_back(s);
  std::string why;
  if (parts.png && !s.x.empty() && !app::write_png_plot(dir / (b.name + ".png"), spec, &why))
    std::printf("  (no plot: %s)\n", why.c_str());
  json jb;
  jb["name"] = b.name;
  jb["reference"] = b.reference;
  jb["parameter"] = b.parameter;
  jb["expected_order"] = opt_num(b.expected_order);
  jb["observed_order"] = opt_num(b.observed_order);
  jb["note"] = b.note;
  jb["order_ok"] = verify::order_ok(b);
  jb["ok"] = verify::benchmark_ok(b);
  jb["max_error"] = opt_num(b.max_error);
  // Orders between successive runs (the fit above is over all of them).
  json local = json::array();
  for (std::size_t i = 1; i < b.runs.size(); ++i) {
    const auto& a = b.runs[i - 1];
    const auto& c = b.runs[i];
    const double hr = b.parameter == "resolution" ? c.h / a.h : a.h / c.h;
    local.push_back(a.error > 1e-12 && c.error > 1e-12 && hr > 1 ? num(std::log(a.error / c.error) / std::log(hr))
                                                                   : json(nullptr));
  }
  jb["local_orders"] = local;
  jb["runs"] = runs;
  doc["benchmarks"].push_back(jb);
}

// Groups of the stability table for the summary: DEM by scene and time step, LBM by
// operator and tau.
std::string stability_group(const verify::StabilityCase& c) {
  std::istringstream in(c.name);
  std::vector<std::string> t;
  for (std::string w; in >> w;) t.push_back(w);
  if (t.size() >= 2 && t[0] == "dem") {
    std::string dt = t.back();
    if (dt.rfind("dt=auto", 0) == 0) dt = "dt=auto";
    return "dem " + t[1] + " " + dt;
  }
  if (t.size() >= 5 && t[0] == "lbm") return "lbm " + t[3] + " " + t[4];
  return c.name;
}

void output_stability(const fs::path& dir, const std::vector<verify::StabilityCase>& cases, json& doc,
                      std::string& md) {
  {
    struct Count { int n = 0, stable = 0, stopped = 0, silent = 0, inaccurate = 0, refused = 0; };
    std::vector<std::pair<std::string, Count>> groups;
    for (const auto& c : cases) {
      const std::string key = stability_group(c);
      auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == key; });
      if (it == groups.end()) it = groups.insert(groups.end(), {key, Count{}});
      Count& k = it->second;
      ++k.n;
      (c.outcome == "stable" ? k.stable : k.stopped)++;
      if (c.silent_failure) ++k.silent;
      else if (c.inaccurate) ++k.inaccurate;
      if (c.pre_check == "refused") ++k.refused;
    }
    std::ostringstream m;
    m << "\n### Stability envelope\n\n" << cases.size()
      << " runs (every run: stability.csv). Stopped = InstabilityError (exit code 3) or InputError (exit code 2); "
         "silent = finite and not stopped but wrong; inaccurate = bounded but > 10% off the fine-dt reference; "
         "pre-check refused = check_time_step / assess_stability would refuse the run up front.\n\n"
         "| group | runs | stable | stopped | silent | inaccurate | pre-check refused |\n|---|---|---|---|---|---|---|\n";
    for (const auto& [key, k] : groups)
      m << "| " << key << " | " << k.n << " | " << k.stable << " | " << k.stopped << " | " << k.silent << " | "
        << k.inaccurate << " | " << k.refused << " |\n";
    bool any = false;
    for (const auto& c : cases)
      if (c.silent_failure) {
        if (!any) m << "\nSilent failures:\n\n";
        any = true;
        m << "* " << c.name << " (pre-check " << c.pre_check << "): " << c.silent_reason.substr(0, 200) << "\n";
      }
    md += m.str();
  }
  std::ostringstream csv;
  csv << "case,outcome,exit_code,pre_check,energy_gain,accuracy,silent_failure,inaccurate,cause\n";
  for (const auto& c : cases) {
    csv << csv_quote(c.name) << ',' << c.outcome << ',' << c.exit_code << ',' << c.pre_check << ','
        << fmtg(c.energy_gain) << ',' << fmtg(c.accuracy) << ',' << (c.silent_failure ? 1 : 0) << ','
        << (c.inaccurate ? 1 : 0) << ','
        << csv_quote(c.silent_failure ? "SILENT FAILURE: " + c.silent_reason + " | " + c.cause : c.cause) << '\n';
    json j;
    j["case"] = c.name;
    j["outcome"] = c.outcome;
    j["cause"] = c.cause;
    j["exit_code"] = c.exit_code;
    j["pre_check"] = c.pre_check;
    j["energy_gain"] = num(c.energy_gain);
    j["accuracy"] = num(c.accuracy);
    j["silent_failure"] = c.silent_failure;
    j["inaccurate"] = c.inaccurate;
    if (c.silent_failure) j["silent_reason"] = c.silent_reason;
    json p;
    for (const auto& kv : c.params) p[kv.first] = num(kv.second);
    j["params"] = p;
    doc["stability"].push_back(j);
  }
  write_file_atomic(dir / "stability.csv", csv.str());
}

// The drag study: one verify.json benchmark per solid fraction, and one table (signed
// error and wall time by solid fraction and resolution), CSV and error-against-wall-time
// plot for all of them.
void output_drag(const fs::path& dir, const std::vector<verify::Benchmark>& bs, json& doc, std::string& md) {
  for (const auto& b : bs) output_benchmark(dir, b, doc, md, {false, false, false});
  std::vector<double> ds;
  for (const auto& b : bs)
    for (const auto& r : b.runs)
      if (std::find(ds.begin(), ds.end(), r.h) == ds.end()) ds.push_back(r.h);
  std::sort(ds.begin(), ds.end());
  std::ostringstream m;
  m << "\n### coupled_drag\n\nZick & Homsy (1982) dimensionless drag K = F / (6 pi mu a U) of a simple cubic array "
       "of spheres at solid fraction c: one fixed sphere in a periodic cube, Stokes flow (Re ~ 1e-3) driven by a "
       "body force, PSM Noble-Torczynski with TRT, tau = 1, run to a steady force. Each cell: signed error "
       "K/K_ZH - 1 and wall time (s) of the run; columns: cells per sphere diameter. Pass: |error| of the finest run "
       "below the bound. verify.json: benchmarks coupled_drag_c*; error against wall time: coupled_drag.png.\n\n"
       "| c (K_ZH) |";
  for (double d : ds) m << ' ' << fmtg(d) << " |";
  m << " observed order | bound | pass |\n|---|";
  for (std::size_t i = 0; i < ds.size(); ++i) m << "---|";
  m << "---|---|---|\n";
  std::ostringstream csv;
  csv << "c,resolution,error,signed_error,K,K_ref,wall_s,steps,period_cells,reynolds,converged\n";
  app::PlotSpec spec;
  spec.title = "coupled_drag: simple cubic array vs Zick & Homsy, error against wall time";
  spec.xlabel = "wall time (s)";
  spec.ylabel = "|K/K_ZH - 1| (-)";
  spec.logx = spec.logy = true;
  for (const auto& b : bs) {
    const double c = std::stod(b.name.substr(b.name.find("_c") + 2));
    char head[64];
    std::snprintf(head, sizeof head, "%.3f (%.3f)", c, b.runs.empty() ? NAN : extra_of(b.runs.front(), "K_ref"));
    m << "| " << head << " |";
    app::PlotSeries ps;
    ps.title = "c = " + fmtg(c) + " (" + fmtg(b.runs.empty() ? 0 : b.runs.front().h) + " to " +
               fmtg(b.runs.empty() ? 0 : b.runs.back().h) + " cells/d)";
    ps.style = "linespoints";
    for (double d : ds) {
      const auto it = std::find_if(b.runs.begin(), b.runs.end(), [&](const auto& r) { return r.h == d; });
      if (it == b.runs.end()) {
        m << " |";
        continue;
      }
      const double se = extra_of(*it, "signed_error");
      char cell[64];
      std::snprintf(cell, sizeof cell, " %+.1f%% (%.2g s)%s |", 100 * se, it->wall_s,
                    std::isfinite(it->error) ? "" : " not converged");
      m << cell;
      csv << fmtg(c) << ',' << fmtg(d) << ',' << fmtg(it->error) << ',' << fmtg(se) << ','
          << fmtg(extra_of(*it, "K")) << ',' << fmtg(extra_of(*it, "K_ref")) << ',' << fmtg(it->wall_s) << ','
          << fmtg(it->steps) << ',' << fmtg(extra_of(*it, "period_cells")) << ',' << fmtg(extra_of(*it, "reynolds"))
          << ',' << fmtg(extra_of(*it, "converged")) << '\n';
      if (it->error > 0 && it->wall_s > 0) ps.x.push_back(it->wall_s), ps.y.push_back(it->error);
    }
    m << ' ' << (b.observed_order ? fmtg(*b.observed_order) : std::string("none")) << " | "
      << (b.max_error ? fmtg(*b.max_error) : std::string("-")) << " | " << (verify::benchmark_ok(b) ? "yes" : "**no**") << " |\n";
    if (!ps.x.empty()) spec.series.push_back(ps);
  }
  m << "\n" << (bs.empty() ? std::string() : bs.front().note) << ".\n";
  md += m.str();
  write_file_atomic(dir / "coupled_drag.csv", csv.str());
  std::string why;
  if (!spec.series.empty() && !app::write_png_plot(dir / "coupled_drag.png", spec, &why))
    std::printf("  (no plot: %s)\n", why.c_str());
}

// ten Cate settling: the benchmark, plus the trajectories (CSV) and the settling speed
// against time (PNG) with the measured curve and u_inf.
void output_settling(const fs::path& dir, const verify::SettlingStudy& st, json& doc, std::string& md) {
  const verify::Benchmark& b = st.bench;
  output_benchmark(dir, b, doc, md);
  std::ostringstream csv;
  csv << "resolution,time_s,height_m,speed_m_per_s\n";
  app::PlotSpec spec;
  spec.title = b.name + ": settling speed against time";
  spec.xlabel = "time (s)";
  spec.ylabel = "settling speed (m/s)";
  double t_end = 0;
  for (const auto& tr : st.trajectories) {
    app::PlotSeries ps;
    ps.title = fmtg(tr.cells_per_diameter) + " cells per diameter";
    for (std::size_t i = 0; i < tr.time.size(); ++i) {
      csv << fmtg(tr.cells_per_diameter) << ',' << fmtg(tr.time[i]) << ',' << fmtg(tr.height[i]) << ','
          << fmtg(tr.speed[i]) << '\n';
      ps.x.push_back(tr.time[i]);
      ps.y.push_back(tr.speed[i]);
      t_end = std::max(t_end, tr.time[i]);
    }
    spec.series.push_back(ps);
  }
  if (st.fluid >= 1 && st.fluid <= 4 && t_end > 0) {
    app::PlotSeries ref;
    ref.title = "ten Cate et al. (2002), measured in the box";
    ref.style = "points";
    for (const coupling::ten_cate::Point& q : coupling::ten_cate::measured_speed(st.fluid)) {
      ref.x.push_back(q.t);
      ref.y.push_back(q.value);
    }
    spec.series.push_back(ref);
    app::PlotSeries inf;
    inf.title = "u_inf (unbounded fluid)";
    const double u = extra_of(b.runs.front(), "u_infinity");
    inf.x = {0, t_end};
    inf.y = {u, u};
    spec.series.push_back(inf);
  }
  write_file_atomic(dir / (b.name + "_trajectory.csv"), csv.str());
  std::string why;
  if (t_end > 0 && !app::write_png_plot(dir / (b.name + "_speed.png"), spec, &why))
    std::printf("  (no plot: %s)\n", why.c_str());
  md += "\nSettling speed against time: " + b.name + "_speed.png (data: " + b.name + "_trajectory.csv).\n";
}

void output_stiff(const std::vector<verify::StiffVerdict>& vs, json& doc, std::string& md) {
  std::ostringstream m;
  m << "\n### coupled_stiff\n\nThe paper's fluid (1000 kg/m^3, 0.1 cP) at 6 cells per mean grain diameter "
       "(1.15 mm) with a Hele-Shaw inlet pressure, in acoustic scaling at Mach 0.1 of the Bernoulli speed "
       "(coupling::stiff_case). Pass: refused up front with the reason and the resolution or viscosity that would "
       "be needed; an accepted unstable setup is a failure.\n\n"
       "| operator | inlet (Pa) | tau - 1/2 | cell Reynolds | verdict | stable at | pass |\n"
       "|---|---|---|---|---|---|---|\n";
  std::printf("\ncoupled_stiff  (0.1 cP at 6 cells per diameter, Hele-Shaw inlet pressure)\n");
  for (const auto& v : vs) {
    m << "| " << v.collision << " | " << fmtg(v.pressure) << " | " << fmtg(v.tau - 0.5) << " | "
      << fmtg(v.cell_reynolds) << " | " << (v.refused ? "refused: " + v.reason : std::string("accepted")) << " | dx <= "
      << fmtg(v.dx_for_stability) << " m (" << fmtg(v.cells_per_diameter_for_stability)
      << " cells per diameter) or mu >= " << fmtg(v.viscosity_for_stability) << " Pa s | "
      << (v.ok ? "yes" : "**no**") << " |\n";
    std::printf("  %s: %s%s\n", v.collision.c_str(), v.refused ? "refused: " : "ACCEPTED", v.reason.c_str());
    json j;
    j["collision"] = v.collision;
    j["pressure_pa"] = num(v.pressure);
    j["viscosity_pa_s"] = num(v.viscosity);
    j["cells_per_diameter"] = num(v.cells_per_diameter);
    j["tau"] = num(v.tau);
    j["mach"] = num(v.mach);
    j["cell_reynolds"] = num(v.cell_reynolds);
    j["refused"] = v.refused;
    j["reason"] = v.reason;
    j["dx_for_stability_m"] = num(v.dx_for_stability);
    j["cells_per_diameter_for_stability"] = num(v.cells_per_diameter_for_stability);
    j["viscosity_for_stability_pa_s"] = num(v.viscosity_for_stability);
    j["text"] = v.text;
    j["ok"] = v.ok;
    j["wall_s"] = num(v.wall_s);
    doc["coupled_stiff"].push_back(j);
  }
  m << "\nThe full reports:\n\n```\n";
  for (const auto& v : vs) m << v.text;
  m << "```\n";
  md += m.str();
}

}  // namespace

int run_verify(const Options& o, int threads) {
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path dir = o.out_dir.empty() ? fs::path("runs/verify") : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("verify: cannot create " + dir.string() + ": " + ec.message());

  std::vector<std::string> names = {"hertz_impact",         "cohesive_pair",    "poiseuille_bgk",
                                          "poiseuille_trt",       "taylor_green",     "coupled_drag",
                                          "coupled_permeability", "coupled_settling", "coupled_stiff",
                                          "stability_dem",        "stability_lbm"};
  for (const auto& n : verify::coupled_pack_names()) names.push_back(n);
  const std::string only = o.positional.empty() ? std::string() : o.positional[0];
  auto selected = [&](const std::string& n) { return only.empty() || n.rfind(only, 0) == 0; };
  if (!only.empty() && std::none_of(names.begin(), names.end(), selected)) {
    std::string list;
    for (const auto& n : names) list += " " + n;
    throw InputError("verify: unknown benchmark '" + only + "'; known (a prefix selects several):" + list +
                     " (stability: both stability studies, poiseuille: both operators, coupled: the coupled "
                     "studies)");
  }
  std::printf("softsand verify%s: %d threads, output in %s\n", o.quick ? " --quick" : "", threads, dir.string().c_str());

  json doc;
  doc["quick"] = o.quick;
  doc["threads"] = threads;
  doc["benchmarks"] = json::array();
  doc["stability"] = json::array();
  doc["coupled_stiff"] = json::array();
  bool ok = true;
  std::string md = std::string("# softsand verify") + (o.quick ? " --quick" : "") + "\n";
  std::vector<verify::Benchmark> benches;
  if (selected("hertz_impact")) benches.push_back(verify::hertz_impact(o.quick));
  if (selected("cohesive_pair")) benches.push_back(verify::cohesive_pair(o.quick));
  if (selected("poiseuille_bgk")) benches.push_back(verify::poiseuille(false, o.quick));
  if (selected("poiseuille_trt")) benches.push_back(verify::poiseuille(true, o.quick));
  if (selected("taylor_green")) benches.push_back(verify::taylor_green(o.quick));
  for (const auto& b : benches) {
    output_benchmark(dir, b, doc, md);
    if (!verify::benchmark_ok(b)) {
      ok = false;
      std::printf("  ** %s: observed order does not match the expected one\n", b.name.c_str());
    }
  }

  // Coupled LBM-DEM studies.
  std::vector<verify::Benchmark> coupled;
  if (selected("coupled_drag")) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto drag = verify::coupled_drag(o.quick);
    output_drag(dir, drag, doc, md);
    coupled.insert(coupled.end(), drag.begin(), drag.end());
    std::printf("  coupled_drag: %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (selected("coupled_permeability")) {
    coupled.push_back(verify::coupled_permeability(o.quick));
    output_benchmark(dir, coupled.back(), doc, md);
  }
  for (auto& b : verify::coupled_pack(o.quick, selected)) {
    coupled.push_back(std::move(b));
    output_benchmark(dir, coupled.back(), doc, md);
  }
  if (selected("coupled_settling"))
    for (const auto& st : verify::coupled_settling(o.quick)) {
      output_settling(dir, st, doc, md);
      coupled.push_back(st.bench);
    }
  for (const auto& b : coupled)
    if (!verify::benchmark_ok(b)) {
      ok = false;
      std::printf("  ** %s: the finest run's error %s exceeds its bound %s\n", b.name.c_str(),
                  b.runs.empty() ? "(none)" : fmtg(b.runs.back().error).c_str(),
                  b.max_error ? fmtg(*b.max_error).c_str() : "-");
    }
  if (selected("coupled_stiff")) {
    const auto vs = verify::coupled_stiff();
    output_stiff(vs, doc, md);
    for (const auto& v : vs)
      if (!v.ok) {
        ok = false;
        std::printf("  ** coupled_stiff (%s): not refused with a reason\n", v.collision.c_str());
      }
  }

  std::vector<verify::StabilityCase> cases;
  if (selected("stability_dem")) {
    auto c = verify::stability_dem(o.quick);
    cases.insert(cases.end(), c.begin(), c.end());
  }
  if (selected("stability_lbm")) {
    auto c = verify::stability_lbm(o.quick);
    cases.insert(cases.end(), c.begin(), c.end());
  }
  if (!cases.empty()) {
    int stable = 0, stopped = 0, silent = 0, inaccurate = 0;
    std::printf("\nstability envelope: %zu runs\n", cases.size());
    for (const auto& c : cases) {
      (c.outcome == "stable" ? stable : stopped)++;
      if (c.inaccurate && !c.silent_failure && c.pre_check != "refused") {
        ++inaccurate;
        std::printf("  inaccurate (not a blow-up): %s: %s\n", c.name.c_str(), c.cause.substr(0, 120).c_str());
      }
      if (c.silent_failure) {
        ++silent;
        std::printf("  ** SILENT FAILURE: %s: %s\n", c.name.c_str(), c.silent_reason.c_str());
      }
    }
    std::printf("  %d stable, %d stopped, %d silent failures, %d inaccurate at an accepted dt (table: %s)\n", stable,
                stopped, silent, inaccurate,
                (dir / "stability.csv").string().c_str());
    if (silent > 0) ok = false;
    output_stability(dir, cases, doc, md);
  }
  doc["ok"] = ok;
  doc["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  write_json_atomic(dir / "verify.json", doc);
  {
    char line[160];
    std::snprintf(line, sizeof line, "\nWall time of this verify: %.1f s on %d threads.\n", doc["wall_s"].get<double>(),
                  threads);
    md += line;
  }
  write_file_atomic(dir / "summary.md", md);
  std::printf("\nverify: %s in %.1f s; %s\n", ok ? "all checks passed" : "CHECKS FAILED", doc["wall_s"].get<double>(),
              (dir / "verify.json").string().c_str());
  return ok ? 0 : 1;
}

}  // namespace softsand::app
