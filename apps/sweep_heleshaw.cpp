#include "apps/sweep_heleshaw.hpp"

#include "apps/dem_case.hpp"
#include "apps/plot.hpp"
#include "apps/sweep_common.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/json_output.hpp"
#include "core/log.hpp"
#include "core/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

namespace softsand::app {

namespace fs = std::filesystem;

bool is_heleshaw_sweep(const std::string& file) {
  // Loading only parses (and refuses a missing or malformed file); no key is read here.
  return CaseFile::load(file, {}, "sweep").root().has("inlet_pressure");
}

HeleShawSweepSpec load_heleshaw_sweep(const std::string& file) {
  CaseFile cf = CaseFile::load(file, {}, "sweep");
  ConfigNode r = cf.root();
  HeleShawSweepSpec s;
  const SweepCommonKeys k = read_common_sweep_keys(r, file);
  s.name = k.name, s.case_file = k.case_file, s.cohesion_key = k.cohesion_key, s.cohesions = k.cohesions;
  s.shared_stages = k.shared_stages, s.measure_stage = k.measure_stage, s.result_stage = k.result_stage;
  const std::string& rel = k.case_as_written;
  ConfigNode p = r.child("inlet_pressure", "fracture study: the inlet pressures");
  s.pressure_key = p.text("key", "fracture study: key path of the injection stage's inlet pressure (as for --set)");
  s.pressures = p.quantity_list("values", dim::pressure, Range::positive(), "fracture study: inlet pressures p_i");
  p.finish();
  for (const auto* list : {&s.cohesions, &s.pressures}) {
    std::vector<double> v = *list;
    std::sort(v.begin(), v.end());
    if (std::adjacent_find(v.begin(), v.end()) != v.end())
      r.fail(list == &s.cohesions ? "cohesion" : "inlet_pressure", "a value is listed twice");
    if (v.empty()) r.fail(list == &s.cohesions ? "cohesion" : "inlet_pressure", "needs at least one value");
  }
  if (auto e = r.optional_child("equal_sigma", "fracture study: tune the piston force per cohesion to one Sigma")) {
    HeleShawSweepSpec::EqualSigma q;
    q.target = e->quantity("target", dim::pressure, Range::positive(), "the mean stress Sigma before injection");
    q.force_key = e->text("force_key", "key path of the compaction stage's piston force (as for --set)");
    q.first_force = e->quantity("first_force", dim::force, Range::positive(), "the first preparation's force");
    q.tolerance = e->number("tolerance", 0.05, Range::open(0, 1), "accepted |Sigma / target - 1|");
    q.max_preparations = static_cast<int>(
        e->integer("max_preparations", 4, Range::closed(1, 20), "preparations per cohesion at most"));
    e->finish();
    s.equal_sigma = q;
  }
  if (auto u = r.optional_child("ucs_fit", "fracture study: UCS [MPa] = k (Ch Phi_c [MPa])^n, to label by strength")) {
    s.ucs_k = u->number("prefactor_mpa", Range::positive(), "k (the paper: 0.01)");
    s.ucs_n = u->number("exponent", 3.0, Range::positive(), "n (the paper: 3)");
    u->finish();
  }
  r.finish();
  CaseFile inner = CaseFile::load(s.case_file);
  if (inner.root().has("inlet_pressure") || inner.root().has("lateral_force") || inner.root().has("cohesion"))
    r.fail("case", "'" + rel + "' is a sweep file, not a case file (a sweep cannot sweep a sweep)");
  const DemCase dc = load_dem_case(inner.root());
  std::vector<std::string> stages;
  for (const StageSpec& st : dc.stages) stages.push_back(st.name);
  std::string names;
  for (const std::string& n : stages) names += (names.empty() ? "" : ", ") + n;
  const auto index_of = [&](const std::string& n) {
    return static_cast<long long>(std::find(stages.begin(), stages.end(), n) - stages.begin());
  };
  for (const char* key : {"measure_stage", "result_stage"}) {
    const std::string& v = std::string(key) == "measure_stage" ? s.measure_stage : s.result_stage;
    if (index_of(v) == static_cast<long long>(stages.size()))
      r.fail(key, "'" + v + "' is not a stage of " + s.case_file + " (stages: " + names + ")");
  }
  if (s.shared_stages < 1 || s.shared_stages >= static_cast<long long>(stages.size()))
    r.fail("shared_stages", "the preparation (" + std::to_string(s.shared_stages) + " stages) must leave the injection "
                                "to run; " + s.case_file + " has " + std::to_string(stages.size()) + " stages");
  if (index_of(s.measure_stage) >= s.shared_stages)
    r.fail("measure_stage", "'" + s.measure_stage + "' must be one of the preparation's stages");
  if (index_of(s.result_stage) < s.shared_stages)
    r.fail("result_stage", "'" + s.result_stage + "' must come after the preparation");
  return s;
}

double next_equal_sigma_force(const std::vector<double>& forces, const std::vector<double>& sigmas, double target) {
  const std::size_t n = std::min(forces.size(), sigmas.size());
  if (n == 0) throw InputError("equal_sigma: no preparation to correct");
  const double f = forces[n - 1], s = sigmas[n - 1];
  double next = s > 0 ? f * target / s : 2 * f;
  if (n >= 2) {
    const double df = forces[n - 1] - forces[n - 2], ds = sigmas[n - 1] - sigmas[n - 2];
    // The secant only where Sigma rose with the force: noise between two close forces can
    // give a slope of the wrong sign, which would send the force the wrong way.
    if (df != 0 && ds / df > 0) next = f + (target - s) * df / ds;
  }
  return std::clamp(next, 0.25 * f, 4.0 * f);
}

namespace {

std::string fmt(double v) { return sweep_number(v); }

// A measure in a caption: -1 is "not measured".
std::string fmt3(double v) {
  if (v == -1) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// The measures of one injection read from its stage entry, in the table's order.
const std::vector<std::string>& measure_keys() {
  static const std::vector<std::string> k{"fracture_area_cells",      "fracture_area_m2",    "fracture_branches",
                                          "fracture_tips",            "fracture_junctions",  "fracture_radial_reach",
                                          "fracture_angular_coverage", "fracture_dimension", "grains_displaced",
                                          "inflow_rate_m3s",          "outflow_over_inflow", "max_fluid_speed_m_s",
                                          "wall_time_s"};
  return k;
}

struct Preparation {
  std::string status = "failed", folder, checkpoint;
  double force = -1;  // the piston force used (-1: the case's own, not swept)
  double sigma = 0, phi = 0, z_c = 0, phi_c = 0;
  bool sigma_converged = true;
};

}  // namespace

int run_heleshaw_sweep(const Options& o, int threads) {
  const HeleShawSweepSpec s = load_heleshaw_sweep(o.case_file);
  const fs::path dir = o.out_dir.empty() ? fs::path("runs") / s.name : fs::path(o.out_dir);
  prepare_sweep_folder(dir, o);
  CaseFile base = CaseFile::load(s.case_file, o.overrides);
  const DemCase dc = load_dem_case(base.root());
  const std::string prep_stage = dc.stages[static_cast<std::size_t>(s.shared_stages - 1)].name;
  Log& log = Log::get();

  std::vector<std::string> columns{"cohesion_pa", "lateral_force_n", "sigma_pa", "sigma_converged", "phi", "z_c",
                                   "Phi_c", "ucs_fit_pa", "inlet_pressure_pa", "p_over_sigma"};
  for (const std::string& k : measure_keys()) columns.push_back(k);
  columns.push_back("ok");
  CsvSeries table(dir / "sweep.csv", columns);
  nlohmann::json runs = nlohmann::json::array();
  std::vector<std::string> failed;
  bool interrupted = false, any_unstable = false;
  // Per run (cohesion index, pressure index): its measures, for the montage and the plots.
  std::map<std::pair<std::size_t, std::size_t>, nlohmann::json> results;
  std::vector<Preparation> preps(s.cohesions.size());

  const auto prepare = [&](std::size_t ci) {
    Preparation best;
    std::vector<double> forces, sigmas;
    const int tries = s.equal_sigma ? s.equal_sigma->max_preparations : 1;
    double force = s.equal_sigma ? s.equal_sigma->first_force : -1;  // -1: the case's own
    for (int k = 0; k < tries; ++k) {
      Options p = o;
      p.command = "run";
      p.resume = false;
      p.case_file = s.case_file;
      p.overrides.push_back(s.cohesion_key + "=" + fmt(s.cohesions[ci]));
      if (s.equal_sigma) p.overrides.push_back(s.equal_sigma->force_key + "=" + fmt(force));
      p.out_dir = (dir / ("prep_Ch" + std::to_string(ci) + (s.equal_sigma ? "_try" + std::to_string(k) : ""))).string();
      p.overwrite = false;
      p.restart.clear();
      p.until_stage = prep_stage;
      log.info("sweep: preparation " + p.out_dir + " with " + p.overrides.back());
      Preparation prep;
      prep.status = run_or_keep(p, threads, o.resume, "stopped_after_stage");
      prep.folder = p.out_dir;
      prep.force = force;
      prep.checkpoint = (fs::path(p.out_dir) / ("checkpoint_" + prep_stage + ".h5")).string();
      if (prep.status != "ok") return prep;
      const nlohmann::json summary = read_summary(p.out_dir);
      const nlohmann::json* m = find_stage(summary, s.measure_stage);
      if (!m || !m->contains("measurements")) {
        prep.status = "failed";
        return prep;
      }
      const auto& mm = (*m)["measurements"];
      prep.sigma = mm.value("sigma_pa", 0.0), prep.phi = mm.value("phi", 0.0);
      prep.z_c = mm.value("z_c", 0.0), prep.phi_c = mm.value("Phi_c", 0.0);
      if (!s.equal_sigma) return prep;
      const double miss = std::fabs(prep.sigma / s.equal_sigma->target - 1);
      if (best.status != "ok" || miss < std::fabs(best.sigma / s.equal_sigma->target - 1)) best = prep;
      log.info("sweep: Ch = " + fmt(s.cohesions[ci]) + " Pa, F_lat = " + fmt(force) + " N: Sigma = " +
               fmt3(prep.sigma) + " Pa (target " + fmt3(s.equal_sigma->target) + " Pa)");
      if (miss <= s.equal_sigma->tolerance) return best;
      forces.push_back(force), sigmas.push_back(prep.sigma);
      force = next_equal_sigma_force(forces, sigmas, s.equal_sigma->target);
    }
    best.sigma_converged = false;
    log.warn("sweep: Ch = " + fmt(s.cohesions[ci]) + " Pa: Sigma " + fmt3(best.sigma) + " Pa after " +
             std::to_string(tries) + " preparations is not within the tolerance of the target; the closest is used");
    return best;
  };

  for (std::size_t ci = 0; ci < s.cohesions.size() && !interrupted; ++ci) {
    const std::string chset = s.cohesion_key + "=" + fmt(s.cohesions[ci]);
    Preparation& prep = preps[ci] = prepare(ci);
    if (prep.status == "interrupted") {
      interrupted = true;
      break;
    }
    if (prep.status != "ok") {
      failed.push_back(prep.folder + " (preparation, " + chset + "): " + prep.status + "; its " +
                       std::to_string(s.pressures.size()) + " injections skipped");
      any_unstable = any_unstable || prep.status == "unstable";
      continue;
    }
    const double ucs = s.ucs_k ? 1e6 * *s.ucs_k * std::pow(s.cohesions[ci] * prep.phi_c * 1e-6, s.ucs_n) : -1.0;
    for (std::size_t pi = 0; pi < s.pressures.size(); ++pi) {
      Options r = o;
      r.command = "run";
      r.resume = false;
      r.case_file = s.case_file;
      r.overrides.push_back(chset);
      if (s.equal_sigma) r.overrides.push_back(s.equal_sigma->force_key + "=" + fmt(prep.force));
      r.overrides.push_back(s.pressure_key + "=" + fmt(s.pressures[pi]));
      r.out_dir = (dir / ("inject_Ch" + std::to_string(ci) + "_p" + std::to_string(pi))).string();
      r.overwrite = false;
      r.restart = prep.checkpoint;
      r.until_stage.clear();
      log.info("sweep: " + chset + ", " + r.overrides.back());
      const std::string status = run_or_keep(r, threads, o.resume, "completed");
      const nlohmann::json summary = read_summary(r.out_dir);
      const nlohmann::json* st = find_stage(summary, s.result_stage);
      const bool ok = status == "ok" && st != nullptr;
      if (!ok && status != "interrupted") {
        failed.push_back(r.out_dir + " (" + chset + ", " + r.overrides.back() + "): " +
                         (status == "ok" ? "no stage '" + s.result_stage + "' in its summary" : status));
        any_unstable = any_unstable || status == "unstable";
      }
      // Sigma at the start of the injection (the same state as the preparation's end).
      const double sigma = ok ? st->value("sigma_pa_before", prep.sigma) : prep.sigma;
      std::vector<double> row{s.cohesions[ci], prep.force,     sigma,  prep.sigma_converged ? 1.0 : 0.0,
                              prep.phi,        prep.z_c,       prep.phi_c, ucs, s.pressures[pi],
                              sigma > 0 ? s.pressures[pi] / sigma : -1.0};
      nlohmann::json j{{"cohesion_pa", s.cohesions[ci]}, {"inlet_pressure_pa", s.pressures[pi]},
                       {"lateral_force_n", prep.force}, {"sigma_pa", sigma}, {"status", status},
                       {"folder", r.out_dir}, {"preparation", prep.folder}};
      for (const std::string& k : measure_keys()) {
        // -1: not measured (a failed run, or a case without a fracture grid).
        const double v = ok && st->contains(k) && (*st)[k].is_number() ? (*st)[k].get<double>() : -1.0;
        row.push_back(v);
        j[k] = v;
      }
      if (ok && st->contains("fracture_image")) j["fracture_image"] = (fs::path(r.out_dir) / (*st)["fracture_image"].get<std::string>()).string();
      row.push_back(ok ? 1.0 : 0.0);
      table.add(row);
      table.flush();
      runs.push_back(j);
      if (ok) results[{ci, pi}] = j;
      if (status == "interrupted") {
        interrupted = true;
        break;
      }
    }
  }

  nlohmann::json out{{"sweep", s.name}, {"case", s.case_file}, {"runs", runs}};
  if (s.equal_sigma) out["equal_sigma_target_pa"] = s.equal_sigma->target;
  write_json_atomic(dir / "sweep.json", out);

  // The montage: pressure increasing left to right, cohesion (consolidation) top to bottom.
  MontageSpec m;
  m.title = "Fracture patterns of " + s.name + " (red: opened by the injection)";
  m.rows = static_cast<int>(s.cohesions.size());
  m.cols = static_cast<int>(s.pressures.size());
  for (std::size_t ci = 0; ci < s.cohesions.size(); ++ci) {
    const Preparation& prep = preps[ci];
    m.row_labels.push_back("Ch = " + fmt3(1e-3 * s.cohesions[ci]) + " kPa\nSigma = " + fmt3(1e-3 * prep.sigma) + " kPa");
    for (std::size_t pi = 0; pi < s.pressures.size(); ++pi) {
      MontageTile t;
      t.title = "p_i = " + fmt3(1e-3 * s.pressures[pi]) + " kPa" +
                (prep.sigma > 0 ? " (" + fmt3(s.pressures[pi] / prep.sigma) + " Sigma)" : "");
      const auto it = results.find({ci, pi});
      if (it == results.end()) {
        t.caption = "no result";
      } else {
        const nlohmann::json& j = it->second;
        t.image = j.value("fracture_image", "");
        t.caption = "area " + fmt3(j["fracture_area_cells"].get<double>()) + " cells, tips " +
                    fmt3(j["fracture_tips"].get<double>()) + ", branches " + fmt3(j["fracture_branches"].get<double>()) +
                    "\nreach " + fmt3(j["fracture_radial_reach"].get<double>()) + ", coverage " +
                    fmt3(j["fracture_angular_coverage"].get<double>()) + ", D " +
                    fmt3(j["fracture_dimension"].get<double>()) + ", displaced " +
                    fmt3(j["grains_displaced"].get<double>());
      }
      m.tiles.push_back(t);
    }
  }
  std::string why;
  if (!results.empty() && !write_png_montage(dir / "fracture_montage.png", m, &why)) log.warn(why);

  // Each measure against p_i / Sigma (one curve per cohesion) and, with a UCS fit, against
  // the UCS (one curve per pressure).
  const std::vector<std::pair<std::string, std::string>> plotted{
      {"fracture_area_cells", "fracture area (cells of the slice)"},
      {"fracture_tips", "fracture tips"},
      {"fracture_branches", "fracture branches"},
      {"fracture_radial_reach", "radial reach / cell radius"},
      {"fracture_angular_coverage", "angular coverage around the inlet"},
      {"fracture_dimension", "box-counting dimension"},
      {"grains_displaced", "grains displaced more than a diameter"}};
  for (const auto& [key, label] : plotted) {
    PlotSpec ps{label + " against p_i / Sigma", "inlet pressure / Sigma", label, false, false, {}};
    PlotSpec pu{label + " against the UCS (fit)", "UCS (kPa)", label, true, false, {}};
    for (std::size_t ci = 0; ci < s.cohesions.size(); ++ci) {
      PlotSeries c{"Ch = " + fmt3(1e-3 * s.cohesions[ci]) + " kPa", {}, {}, "linespoints"};
      for (std::size_t pi = 0; pi < s.pressures.size(); ++pi) {
        const auto it = results.find({ci, pi});
        if (it == results.end() || !(preps[ci].sigma > 0) || it->second[key].get<double>() < 0) continue;
        c.x.push_back(s.pressures[pi] / preps[ci].sigma);
        c.y.push_back(it->second[key].get<double>());
      }
      if (!c.x.empty()) ps.series.push_back(c);
    }
    if (!ps.series.empty() && !write_png_plot(dir / (key + "_vs_p_over_sigma.png"), ps, &why)) log.warn(why);
    if (!s.ucs_k) continue;
    for (std::size_t pi = 0; pi < s.pressures.size(); ++pi) {
      PlotSeries c{"p_i = " + fmt3(1e-3 * s.pressures[pi]) + " kPa", {}, {}, "linespoints"};
      for (std::size_t ci = 0; ci < s.cohesions.size(); ++ci) {
        const auto it = results.find({ci, pi});
        const double ucs = 1e6 * *s.ucs_k * std::pow(s.cohesions[ci] * preps[ci].phi_c * 1e-6, s.ucs_n);
        if (it == results.end() || !(ucs > 0) || it->second[key].get<double>() < 0) continue;
        c.x.push_back(1e-3 * ucs);
        c.y.push_back(it->second[key].get<double>());
      }
      if (!c.x.empty()) pu.series.push_back(c);
    }
    if (!pu.series.empty() && !write_png_plot(dir / (key + "_vs_ucs.png"), pu, &why)) log.warn(why);
  }

  if (interrupted) {
    log.info("sweep interrupted: " + std::to_string(results.size()) + " injections with a result so far; continue "
             "with softsand sweep " + o.case_file + " --out " + dir.string() + " --resume");
    return static_cast<int>(ExitCode::interrupted);
  }
  log.info("sweep finished: " + std::to_string(results.size()) + " injections with a result; results in " +
           dir.string());
  return finished_sweep_exit_code(failed, any_unstable);
}

}  // namespace softsand::app
