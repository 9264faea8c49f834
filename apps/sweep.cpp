#include "apps/sweep.hpp"

#include "apps/sweep_common.hpp"
#include "apps/sweep_heleshaw.hpp"

#include "apps/plot.hpp"
#include "apps/text_format.hpp"
#include "apps/dem_case.hpp"
#include "apps/runner.hpp"
#include "apps/run_folder.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/json_output.hpp"
#include "core/log.hpp"
#include "core/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace softsand::app {

namespace fs = std::filesystem;

double student_t95(int dof) {
  // Tabulated two-sided 95% quantiles of Student's t (standard tables), then the normal limit.
  static constexpr double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return 0;
  if (dof <= 30) return t[dof - 1];
  return dof <= 60 ? 2.000 : dof <= 120 ? 1.980 : 1.960;
}

PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (x[i] > 0 && y[i] > 0) lx.push_back(std::log(x[i])), ly.push_back(std::log(y[i]));
  PowerLaw p;
  const int n = static_cast<int>(lx.size());
  p.points = n;
  if (n < 2) return p;
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) mx += lx[i], my += ly[i];
  mx /= n, my /= n;
  double sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) sxx += (lx[i] - mx) * (lx[i] - mx), sxy += (lx[i] - mx) * (ly[i] - my);
  if (!(sxx > 0)) return p;
  p.exponent = sxy / sxx;
  const double a = my - p.exponent * mx;
  p.prefactor = std::exp(a);
  p.mean_log_x = mx, p.sxx = sxx;
  if (n > 2) {
    double ss = 0;
    for (int i = 0; i < n; ++i) ss += std::pow(ly[i] - a - p.exponent * lx[i], 2);
    p.residual_sd = std::sqrt(ss / (n - 2));
    p.se_exponent = p.residual_sd / std::sqrt(sxx);
    p.se_log_prefactor = p.residual_sd * std::sqrt(1.0 / n + mx * mx / sxx);
    p.t95 = student_t95(n - 2);
  }
  return p;
}

double PowerLaw::prefactor_lo() const { return prefactor * std::exp(-t95 * se_log_prefactor); }
double PowerLaw::prefactor_hi() const { return prefactor * std::exp(t95 * se_log_prefactor); }

namespace {
double band_half_width(const PowerLaw& p, double x) {
  if (!(x > 0) || p.points < 3) return 0;
  const double d = std::log(x) - p.mean_log_x;
  return p.t95 * p.residual_sd * std::sqrt(1.0 / p.points + d * d / p.sxx);
}
}  // namespace

double PowerLaw::band_lo(double x) const { return prefactor * std::pow(x, exponent) * std::exp(-band_half_width(*this, x)); }
double PowerLaw::band_hi(double x) const { return prefactor * std::pow(x, exponent) * std::exp(band_half_width(*this, x)); }

PostPeak post_peak(const std::vector<double>& strain, const std::vector<double>& stress, double delta) {
  PostPeak r;
  const std::size_t n = std::min(strain.size(), stress.size());
  if (n == 0 || !(delta > 0)) return r;
  std::size_t ip = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (stress[i] > stress[ip]) ip = i;
  r.peak = stress[ip];
  r.strain_at_peak = strain[ip];
  if (!(r.peak > 0)) return r;
  const double e0 = r.strain_at_peak + 0.75 * delta, e1 = r.strain_at_peak + 1.25 * delta;
  if (strain[n - 1] >= e1) {
    double sum = 0;
    int cnt = 0;
    for (std::size_t i = ip; i < n; ++i)
      if (strain[i] >= e0 && strain[i] <= e1) sum += stress[i], ++cnt;
    if (cnt > 0) r.drop = 1.0 - sum / cnt / r.peak;
  }
  // Running mean over a strain window of delta / 4 ending at each point after the peak.
  const double w = 0.25 * delta;
  std::size_t lo = ip;
  double sum = 0;
  for (std::size_t i = ip; i < n; ++i) {
    sum += stress[i];
    while (strain[i] - strain[lo] > w) sum -= stress[lo++];
    if (strain[i] - strain[ip] < w) continue;  // a full window past the peak
    if (sum / static_cast<double>(i - lo + 1) <= 0.5 * r.peak) {
      r.strain_to_half = strain[i] - r.strain_at_peak;
      break;
    }
  }
  return r;
}

SweepSpec load_sweep(const std::string& file) {
  CaseFile cf = CaseFile::load(file, {}, "sweep");
  ConfigNode r = cf.root();
  SweepSpec s;
  const SweepCommonKeys k = read_common_sweep_keys(r, file);
  s.name = k.name, s.case_file = k.case_file, s.cohesion_key = k.cohesion_key, s.cohesions = k.cohesions;
  s.shared_stages = k.shared_stages, s.measure_stage = k.measure_stage, s.result_stage = k.result_stage;
  ConfigNode f = r.child("lateral_force", "UCS study: the piston force values");
  s.force_key = f.text("key", "UCS study: key path of the piston force in the case (as for --set)");
  s.forces = f.quantity_list("values", dim::force, Range::non_negative(), "UCS study: piston forces");
  f.finish();
  const std::string& rel = k.case_as_written;
  r.finish();
  // The swept case, so that a wrong stage name is an input error here and not zeros in
  // sweep.csv after hours of runs. A sweep of a sweep (or any cycle) is refused: a case has
  // no `lateral_force`.
  CaseFile inner = CaseFile::load(s.case_file);
  if (inner.root().has("lateral_force") || inner.root().has("cohesion") || inner.root().has("inlet_pressure"))
    r.fail("case", "'" + rel + "' is a sweep file, not a case file (a sweep cannot sweep a sweep)");
  const DemCase dc = load_dem_case(inner.root());
  std::vector<std::string> stages;
  for (const StageSpec& st : dc.stages) stages.push_back(st.name);
  auto list = [&] {
    std::string j;
    for (const std::string& n : stages) j += (j.empty() ? "" : ", ") + n;
    return j;
  };
  for (const char* key : {"measure_stage", "result_stage"}) {
    const std::string& v = std::string(key) == "measure_stage" ? s.measure_stage : s.result_stage;
    if (std::find(stages.begin(), stages.end(), v) == stages.end())
      r.fail(key, "'" + v + "' is not a stage of " + s.case_file + " (stages: " + list() + ")");
  }
  if (s.shared_stages > static_cast<long long>(stages.size()))
    r.fail("shared_stages", std::to_string(s.shared_stages) + " exceeds the " + std::to_string(stages.size()) +
                                " stages of " + s.case_file);
  return s;
}

namespace {

std::string fmt(double v) { return sweep_number(v); }

// The strain and axial stress columns of a run's stress_strain.csv (empty when absent).
void read_curve(const fs::path& p, std::vector<double>& strain, std::vector<double>& stress) {
  strain.clear(), stress.clear();
  std::ifstream in(p);
  std::string line;
  if (!in || !std::getline(in, line)) return;
  std::vector<std::string> cols;
  {
    std::stringstream h(line);
    for (std::string x; std::getline(h, x, ',');) cols.push_back(x);
  }
  const auto at = [&](const std::string& n) { return std::find(cols.begin(), cols.end(), n) - cols.begin(); };
  const std::size_t ie = at("strain"), is = at("axial_stress_pa");
  if (ie >= cols.size() || is >= cols.size()) return;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> r;
    for (std::string x; std::getline(ss, x, ',');) r.push_back(std::strtod(x.c_str(), nullptr));
    if (r.size() <= std::max(ie, is)) continue;
    strain.push_back(r[ie]), stress.push_back(r[is]);
  }
}

}  // namespace

int run_sweep(const Options& o, int threads) {
  if (is_heleshaw_sweep(o.case_file)) return run_heleshaw_sweep(o, threads);
  const SweepSpec s = load_sweep(o.case_file);
  const fs::path dir = o.out_dir.empty() ? fs::path("runs") / s.name : fs::path(o.out_dir);
  prepare_sweep_folder(dir, o);
  // Stage names of the swept case (the continuations start from the last shared stage).
  CaseFile base = CaseFile::load(s.case_file, o.overrides);
  const DemCase dc = load_dem_case(base.root());
  if (s.shared_stages > static_cast<long long>(dc.stages.size()))
    throw InputError(o.case_file + ": shared_stages exceeds the number of stages of " + s.case_file);
  const std::string shared_name = s.shared_stages > 0 ? dc.stages[s.shared_stages - 1].name : "";
  Log& log = Log::get();

  CsvSeries table(dir / "sweep.csv", {"lateral_force_n", "cohesion_pa", "phi", "z_c", "Phi_c", "sigma_pa", "ucs_pa",
                                      "strain_at_peak", "drop_1pct", "strain_peak_to_half", "ok"});
  // Post-peak measures at this strain increment after the peak (see post_peak()).
  constexpr double post_delta = 0.01;
  std::vector<std::vector<PlotSeries>> curves_by_force(s.forces.size()), norm_by_force(s.forces.size());
  nlohmann::json runs = nlohmann::json::array();
  std::vector<std::vector<double>> ch_by_force(s.forces.size()), ucs_by_force(s.forces.size()),
      chphi_by_force(s.forces.size());
  std::vector<double> all_chphi, all_ucs;
  bool interrupted = false;  // SIGINT/SIGTERM: stop after the current run, keep what is done
  std::vector<std::string> failed;  // "folder (what): status" of every run without a result
  bool any_unstable = false;
  for (std::size_t fi = 0; fi < s.forces.size() && !interrupted; ++fi) {
    const std::string fset = s.force_key + "=" + fmt(s.forces[fi]);
    std::string prep_checkpoint;
    if (s.shared_stages > 0) {
      Options p = o;
      p.command = "run";
      p.case_file = s.case_file;
      p.overrides.push_back(fset);
      p.out_dir = (dir / ("prep_F" + std::to_string(fi))).string();
      p.overwrite = false;
      p.until_stage = shared_name;
      log.info("sweep: preparation with " + fset);
      const std::string prep_status = run_or_keep(p, threads, o.resume, "stopped_after_stage");
      if (prep_status == "interrupted") {
        interrupted = true;
        break;
      }
      if (prep_status != "ok") {
        log.warn("sweep: preparation failed for " + fset + "; its runs are skipped");
        failed.push_back(p.out_dir + " (preparation, " + fset + "): " + prep_status + "; its " +
                         std::to_string(s.cohesions.size()) + " runs skipped");
        any_unstable = any_unstable || prep_status == "unstable";
        continue;
      }
      prep_checkpoint = (fs::path(p.out_dir) / ("checkpoint_" + shared_name + ".h5")).string();
    }
    for (std::size_t ci = 0; ci < s.cohesions.size(); ++ci) {
      Options r = o;
      r.command = "run";
      r.case_file = s.case_file;
      r.overrides.push_back(fset);
      r.overrides.push_back(s.cohesion_key + "=" + fmt(s.cohesions[ci]));
      r.out_dir = (dir / ("run_F" + std::to_string(fi) + "_Ch" + std::to_string(ci))).string();
      r.overwrite = false;
      r.restart = prep_checkpoint;
      r.until_stage.clear();
      log.info("sweep: " + fset + ", " + r.overrides.back());
      const std::string status = run_or_keep(r, threads, o.resume, "completed");
      const nlohmann::json summary = read_summary(r.out_dir);
      const nlohmann::json* m = find_stage(summary, s.measure_stage);
      const nlohmann::json* u = find_stage(summary, s.result_stage);
      nlohmann::json row{{"lateral_force_n", s.forces[fi]}, {"cohesion_pa", s.cohesions[ci]}, {"status", status},
                         {"folder", r.out_dir}};
      double phi = 0, zc = 0, phic = 0, sigma = 0, ucs = 0, eps = 0;
      if (m && m->contains("measurements")) {
        const auto& mm = (*m)["measurements"];
        phi = mm.value("phi", 0.0), zc = mm.value("z_c", 0.0), phic = mm.value("Phi_c", 0.0);
        sigma = mm.value("sigma_pa", 0.0);
      }
      if (u) ucs = u->value("ucs_pa", 0.0), eps = u->value("strain_at_peak", 0.0);
      const bool ok = status == "ok" && u != nullptr && m != nullptr;
      if (!ok && status != "interrupted") {
        failed.push_back(r.out_dir + " (" + fset + ", " + r.overrides.back() + "): " +
                         (status == "ok" ? std::string("no result for stage '") + (u ? s.measure_stage : s.result_stage) +
                                               "' in its summary"
                                         : status));
        any_unstable = any_unstable || status == "unstable";
      }
      std::vector<double> ce, cs;
      if (ok) read_curve(fs::path(r.out_dir) / "stress_strain.csv", ce, cs);
      const PostPeak pp = post_peak(ce, cs, post_delta);
      row.update({{"phi", phi}, {"z_c", zc}, {"Phi_c", phic}, {"sigma_pa", sigma}, {"ucs_pa", ucs},
                  {"strain_at_peak", eps}, {"drop_1pct", pp.drop}, {"strain_peak_to_half", pp.strain_to_half}});
      runs.push_back(row);
      table.add({s.forces[fi], s.cohesions[ci], phi, zc, phic, sigma, ucs, eps, pp.drop, pp.strain_to_half,
                 ok ? 1.0 : 0.0});
      if (!ce.empty()) {
        PlotSeries c{"Ch = " + fmt(1e-3 * s.cohesions[ci]) + " kPa", {}, {}, "lines"};
        for (std::size_t k = 0; k < ce.size(); ++k) c.x.push_back(100 * ce[k]), c.y.push_back(1e-3 * cs[k]);
        PlotSeries cn = c;
        if (pp.peak > 0)
          for (std::size_t k = 0; k < cs.size(); ++k) cn.y[k] = cs[k] / pp.peak;
        curves_by_force[fi].push_back(std::move(c));
        if (pp.peak > 0) norm_by_force[fi].push_back(std::move(cn));
      }
      table.flush();
      if (status == "interrupted") {
        interrupted = true;
        break;
      }
      if (ok) {
        ch_by_force[fi].push_back(s.cohesions[ci]);
        ucs_by_force[fi].push_back(ucs);
        chphi_by_force[fi].push_back(s.cohesions[ci] * phic);
        all_chphi.push_back(s.cohesions[ci] * phic);
        all_ucs.push_back(ucs);
      }
    }
  }

  const PowerLaw fit = fit_power_law(all_chphi, all_ucs);
  // The paper's form and units: UCS [MPa] = k (Ch Phi_c [MPa])^n, fitted in MPa so that k and its
  // interval are read directly; and k with the paper's n = 3 held fixed.
  std::vector<double> chphi_mpa, ucs_mpa;
  for (std::size_t i = 0; i < all_ucs.size(); ++i) chphi_mpa.push_back(1e-6 * all_chphi[i]), ucs_mpa.push_back(1e-6 * all_ucs[i]);
  const PowerLaw fit_mpa = fit_power_law(chphi_mpa, ucs_mpa);
  constexpr double kPaperK = 0.01, kPaperN = 3.0;  // Gago et al.: UCS = 0.01 (Ch Phi_c)^3, MPa
  double a3 = 0;
  int n3 = 0;
  for (std::size_t i = 0; i < ucs_mpa.size(); ++i)
    if (ucs_mpa[i] > 0 && chphi_mpa[i] > 0) a3 += std::log(ucs_mpa[i] / std::pow(chphi_mpa[i], kPaperN)), ++n3;
  nlohmann::json out;
  out["sweep"] = s.name;
  out["case"] = s.case_file;
  out["runs"] = runs;
  out["power_law"] = {{"form", "ucs_pa = prefactor * (Ch_pa * Phi_c)^exponent"},
                      {"prefactor", fit.prefactor},
                      {"exponent", fit.exponent},
                      {"points", fit.points}};
  if (fit_mpa.points >= 2) {
    nlohmann::json f = {{"form", "UCS [MPa] = k (Ch Phi_c [MPa])^n"}, {"k", fit_mpa.prefactor}, {"n", fit_mpa.exponent},
                        {"points", fit_mpa.points}};
    if (fit_mpa.points >= 3) {
      f["k_ci95"] = {fit_mpa.prefactor_lo(), fit_mpa.prefactor_hi()};
      f["n_ci95"] = {fit_mpa.exponent_lo(), fit_mpa.exponent_hi()};
      f["residual_sd_ln"] = fit_mpa.residual_sd;
    }
    out["paper_form"] = f;
  }
  if (n3 > 0) out["paper_form_prefactor_mpa"] = std::exp(a3 / n3);  // k with n = 3 held fixed
  out["paper"] = "UCS = 0.01 (Ch Phi_c)^3 in MPa (Gago et al., Fig. strength against Ch Phi_c)";
  write_json_atomic(dir / "sweep.json", out);

  PlotSpec p1{"UCS against cohesion", "cohesion energy density Ch (kPa)", "UCS (kPa)", false, false, {}};
  PlotSpec p2{"UCS against Ch Phi_c, in the paper's units", "Ch Phi_c (MPa)", "UCS (MPa)", true, true, {}};
  p2.key = "below";  // the points span the whole frame, corner to corner
  for (std::size_t fi = 0; fi < s.forces.size(); ++fi) {
    PlotSeries a{"F_lat = " + fmt(s.forces[fi]) + " N", {}, {}, "linespoints"};
    PlotSeries b = a;
    b.style = "points";
    for (std::size_t k = 0; k < ch_by_force[fi].size(); ++k) {
      a.x.push_back(1e-3 * ch_by_force[fi][k]);
      a.y.push_back(1e-3 * ucs_by_force[fi][k]);
      b.x.push_back(1e-6 * chphi_by_force[fi][k]);
      b.y.push_back(1e-6 * ucs_by_force[fi][k]);
    }
    p1.series.push_back(a);
    p2.series.push_back(b);
  }
  if (fit_mpa.points >= 2) {
    // Ours with its 95% band, and the paper's line, over the range of the points.
    double lo = 1e300, hi = 0;
    for (std::size_t i = 0; i < chphi_mpa.size(); ++i)
      if (chphi_mpa[i] > 0 && ucs_mpa[i] > 0) lo = std::min(lo, chphi_mpa[i]), hi = std::max(hi, chphi_mpa[i]);
    std::string fit_title = "fit: UCS = " + fmt("%.3g", fit_mpa.prefactor) + " (Ch Phi_c)^" + fmt("%.3g", fit_mpa.exponent);
    if (fit_mpa.points >= 3)
      fit_title += " (95%: k " + fmt("%.3g", fit_mpa.prefactor_lo()) + "-" + fmt("%.3g", fit_mpa.prefactor_hi()) + ", n " +
                   fmt("%.3g", fit_mpa.exponent_lo()) + "-" + fmt("%.3g", fit_mpa.exponent_hi()) + ")";
    PlotSeries line{fit_title, {}, {}, "lines lc rgb '#1f77b4'"};
    PlotSeries band_lo{"95% band of the fit", {}, {}, "lines dt 2 lc rgb '#1f77b4'"};
    PlotSeries band_hi{"", {}, {}, "lines dt 2 lc rgb '#1f77b4'"};
    PlotSeries paper{"paper: UCS = 0.01 (Ch Phi_c)^3", {}, {}, "lines lc rgb '#d62728'"};
    for (int k = 0; k <= 20; ++k) {
      const double x = lo * std::pow(hi / lo, k / 20.0);
      line.x.push_back(x), line.y.push_back(fit_mpa.prefactor * std::pow(x, fit_mpa.exponent));
      paper.x.push_back(x), paper.y.push_back(kPaperK * std::pow(x, kPaperN));
      band_lo.x.push_back(x), band_lo.y.push_back(fit_mpa.band_lo(x));
      band_hi.x.push_back(x), band_hi.y.push_back(fit_mpa.band_hi(x));
    }
    p2.series.push_back(line);
    if (fit_mpa.points >= 3) p2.series.insert(p2.series.end(), {band_lo, band_hi});
    p2.series.push_back(paper);
  }
  std::string why;
  // One overlay of the stress-strain curves of all cohesions per lateral force (log stress:
  // the strengths span orders of magnitude).
  for (std::size_t fi = 0; fi < s.forces.size(); ++fi) {
    if (curves_by_force[fi].empty()) continue;
    PlotSpec pc{"Stress-strain curves, F_lat = " + fmt(s.forces[fi]) + " N", "axial strain (%)", "axial stress (kPa)",
                false, true, curves_by_force[fi]};
    if (!write_png_plot(dir / ("stress_strain_F" + std::to_string(fi) + ".png"), pc, &why)) log.warn(why);
    // The same curves over their own peak: softening against brittle drops at a glance.
    PlotSpec pn{"Stress-strain curves over their peak (UCS), F_lat = " + fmt(s.forces[fi]) + " N", "axial strain (%)",
                "axial stress / UCS", false, false, norm_by_force[fi]};
    if (!write_png_plot(dir / ("stress_strain_norm_F" + std::to_string(fi) + ".png"), pn, &why)) log.warn(why);
  }
  if (!write_png_plot(dir / "ucs_vs_ch.png", p1, &why)) log.warn(why);
  if (!write_png_plot(dir / "ucs_vs_ch_phic.png", p2, &why)) log.warn(why);
  if (interrupted) {
    log.info("sweep interrupted: " + std::to_string(all_ucs.size()) + " runs with a UCS so far; results in " +
             dir.string());
    return static_cast<int>(ExitCode::interrupted);
  }
  log.info("sweep finished: " + std::to_string(all_ucs.size()) + " runs with a UCS; fit exponent " +
           fmt(fit.exponent) + "; results in " + dir.string());
  return finished_sweep_exit_code(failed, any_unstable);
}

}  // namespace softsand::app
