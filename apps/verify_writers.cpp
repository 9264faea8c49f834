// The writers of `softsand verify` (see verify.hpp for the files): each benchmark's CSV, PNG
// and its parts of summary.md and verify.json; the drag, settling, stiff and stability tables.
#include "apps/verify_writers.hpp"

#include "apps/plot.hpp"
#include "apps/studies/ten_cate_reference.hpp"
#include "apps/text_format.hpp"
#include "core/fileio.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace softsand::app::verify {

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

double extra_of(const verify::RunResult& r, const std::string& key) {
  for (const auto& kv : r.extra)
    if (kv.first == key) return kv.second;
  return NAN;
}

}  // namespace

std::string fmtg(double v) { return fmt("%.6g", v); }

void output_benchmark(const fs::path& dir, const verify::Benchmark& b, json& doc, std::string& md,
                      OutputParts parts) {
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

namespace {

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

}  // namespace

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

}  // namespace softsand::app::verify
