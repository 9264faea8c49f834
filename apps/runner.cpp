#include "apps/runner.hpp"

#include "apps/dem_case.hpp"
#include "apps/dem_scene.hpp"
#include "apps/peak_memory.hpp"
#include "apps/plot.hpp"
#include "apps/restart_check.hpp"
#include "apps/run_folder.hpp"
#include "apps/sweep.hpp"
#include "apps/sweep_common.hpp"
#include "apps/sweep_heleshaw.hpp"
#include "apps/version.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/json_output.hpp"
#include "core/log.hpp"
#include "core/signals.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <cstdio>
#include <filesystem>
#include <optional>

namespace softsand::app {

namespace fs = std::filesystem;

void RunContext::flush_summary() const {
  if (summary && !dry) write_json_atomic(dir / "summary.json", *summary);
}

namespace {

struct LoadedCase {
  CaseFile file;
  DemCase dem;
};

LoadedCase load_case(const Options& o) {
  CaseFile f = CaseFile::load(o.case_file, o.overrides);
  DemCase d = load_dem_case(f.root());
  return {std::move(f), std::move(d)};
}

fs::path choose_run_dir(const Options& o, const std::string& name) {
  if (!o.out_dir.empty()) return o.out_dir;
  // Default: runs/<name>, or the first free runs/<name>-N; an earlier run is never touched.
  fs::path base = fs::path("runs") / name;
  if (!fs::exists(base) || fs::is_empty(base)) return base;
  for (int k = 2;; ++k) {
    fs::path p = fs::path("runs") / (name + "-" + std::to_string(k));
    if (!fs::exists(p)) return p;
  }
}

// Reads a CSV written by CsvSeries: the header and the rows.
std::pair<std::vector<std::string>, std::vector<std::vector<double>>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  if (std::getline(in, line)) {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cols.push_back(c);
  }
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) r.push_back(std::strtod(c.c_str(), nullptr));
    rows.push_back(r);
  }
  return {cols, rows};
}

void plot_stress_strain(const fs::path& dir, const std::string& title) {
  const fs::path csv = dir / "stress_strain.csv";
  if (!fs::exists(csv)) return;
  auto [cols, rows] = read_csv(csv);
  auto col = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), n) - cols.begin());
  };
  const std::size_t is = col("strain"), ia = col("axial_stress_pa");
  if (is >= cols.size() || ia >= cols.size()) return;
  PlotSeries s{"axial stress on the top plate", {}, {}, "lines"};
  for (const auto& r : rows) {
    s.x.push_back(100.0 * r[is]);
    s.y.push_back(1e-3 * r[ia]);
  }
  PlotSpec spec{"Unconfined compression: " + title, "axial strain (%)", "axial stress (kPa)", false, false, {s}};
  std::string why;
  if (!write_png_plot(dir / "stress_strain.png", spec, &why)) Log::get().warn(why);
}

}  // namespace

bool is_sweep_file(const std::string& file) {
  CaseFile c = CaseFile::load(file, {}, "sweep");
  return (c.root().has("lateral_force") || c.root().has("inlet_pressure")) && c.root().has("case");
}

int check_case(const Options& o) {
  if (is_sweep_file(o.case_file) && is_heleshaw_sweep(o.case_file)) {
    // A fracture sweep: validate it, then check its case at the first cohesion and pressure.
    const HeleShawSweepSpec s = load_heleshaw_sweep(o.case_file);
    Options base = o;
    base.case_file = s.case_file;
    base.overrides.push_back(s.cohesion_key + "=" + sweep_number(s.cohesions.at(0)));
    base.overrides.push_back(s.pressure_key + "=" + sweep_number(s.pressures.at(0)));
    if (s.equal_sigma) base.overrides.push_back(s.equal_sigma->force_key + "=" + sweep_number(s.equal_sigma->first_force));
    std::printf("sweep %s: %zu cohesions x %zu inlet pressures over %s (a preparation of %lld stage(s) per cohesion%s)\n",
                o.case_file.c_str(), s.cohesions.size(), s.pressures.size(), s.case_file.c_str(), s.shared_stages,
                (s.equal_sigma ? ", repeated up to " + std::to_string(s.equal_sigma->max_preparations) +
                                     " times for equal Sigma"
                               : std::string())
                    .c_str());
    return check_case(base);
  }
  if (is_sweep_file(o.case_file)) {
    // A sweep: validate it, then check its case at the first values of the sweep.
    const SweepSpec s = load_sweep(o.case_file);
    Options base = o;
    base.case_file = s.case_file;
    base.overrides.push_back(s.force_key + "=" + std::to_string(s.forces.at(0)));
    base.overrides.push_back(s.cohesion_key + "=" + std::to_string(s.cohesions.at(0)));
    std::printf("sweep %s: %zu lateral forces x %zu cohesions over %s (%lld shared stage(s))\n", o.case_file.c_str(),
                s.forces.size(), s.cohesions.size(), s.case_file.c_str(), s.shared_stages);
    return check_case(base);
  }
  LoadedCase c = load_case(o);
  DemScene scene(c.dem);
  scene.build();
  std::printf("case %s: %s\n", o.case_file.c_str(), c.dem.name.c_str());
  std::fputs(scene.check_report(o.threads > 0 ? o.threads : 0).c_str(), stdout);
  std::printf("check passed: the case is valid\n");
  return 0;
}

int print_keys(const Options& o) {
  for (const std::string& f : o.positional) {
    // Sweep files (they name a case to vary) and case files have their own keys.
    if (is_sweep_file(f) && is_heleshaw_sweep(f)) {
      load_heleshaw_sweep(f);
    } else if (is_sweep_file(f)) {
      load_sweep(f);
    } else {
      CaseFile c = CaseFile::load(f);
      load_dem_case(c.root());
    }
  }
  std::fputs(key_reference_markdown().c_str(), stdout);
  return 0;
}

// Index one past the last stage to run (--until-stage), refused before anything is written.
std::size_t last_stage_to_run(const Options& o, const DemCase& c) {
  if (o.until_stage.empty()) return c.stages.size();
  for (std::size_t k = 0; k < c.stages.size(); ++k)
    if (c.stages[k].name == o.until_stage) return k + 1;
  std::string names;
  for (const StageSpec& s : c.stages) names += (names.empty() ? "" : ", ") + s.name;
  throw InputError("--until-stage " + o.until_stage + ": the case has no such stage (its stages: " + names + ")");
}

int run_case(const Options& o, int threads) {
  const auto wall_start = std::chrono::steady_clock::now();
  // CPU seconds are counted from here, as the wall time: a sweep runs many cases in one process.
  const double cpu_start = process_cpu_s();
  install_interrupt_handlers();
  std::optional<SetupPhase> setup(std::in_place);  // until the first step, a signal exits at once (130)
  LoadedCase c = load_case(o);
  const std::size_t last_stage = last_stage_to_run(o, c.dem);
  // A restart is checked against the case before anything is written.
  std::optional<Checkpoint> restart;
  std::size_t first_stage = 0;
  if (!o.restart.empty()) {
    restart = Checkpoint::load(o.restart);
    if (!restart->has("checkpoint_format") || restart->scalar_int("checkpoint_format") != DemScene::kCheckpointFormat)
      throw InputError("--restart " + o.restart + ": the checkpoint is of format " +
                       (restart->has("checkpoint_format") ? std::to_string(restart->scalar_int("checkpoint_format"))
                                                          : std::string("1 (softsand before named checkpoint fields)")) +
                       "; this softsand reads format " + std::to_string(DemScene::kCheckpointFormat) +
                       " only: rerun the case, or restart with the softsand that wrote it");
    if (restart->text("case_name") != c.dem.name)
      throw InputError("--restart " + o.restart + ": the checkpoint is of case '" + restart->text("case_name") +
                       "', not '" + c.dem.name + "'");
    check_fingerprint(*restart, o.restart, c.file.resolved_yaml());
    first_stage = static_cast<std::size_t>(restart->scalar_int("stage_index"));
    if (first_stage >= last_stage) {
      const std::string done = first_stage == 0 ? "" : c.dem.stages.at(first_stage - 1).name;
      throw InputError("--restart " + o.restart + ": the checkpoint was written after stage '" + done + "'" +
                       (first_stage >= c.dem.stages.size() ? ", the last stage of the case"
                                                           : ", past --until-stage " + o.until_stage) +
                       ": nothing is left to run");
    }
  }
  const fs::path dir = choose_run_dir(o, c.dem.name);
  std::vector<fs::path> inputs = {o.case_file, o.restart};
  if (!c.dem.particles.insert) inputs.push_back(c.dem.particles.file);
  const std::vector<std::string> kept = prepare_run_folder(dir, o.overwrite, inputs);
  Log& log = Log::get();
  log.open_file(dir / "log.txt");
  log.info("softsand " + std::string(version_string()) + " (commit " + git_commit() + "), " +
           std::to_string(threads) + " threads");
  log.info("case " + o.case_file + " -> run folder " + dir.string());
  if (!kept.empty()) {
    std::string list;
    for (const std::string& k : kept) list += (list.empty() ? "" : ", ") + k;
    log.info("--overwrite kept what softsand did not write: " + list);
  }

  nlohmann::json summary;
  summary["softsand_version"] = version_string();
  summary["commit"] = git_commit();
  summary["case"] = c.dem.name;
  summary["case_file"] = o.case_file;
  summary["threads"] = threads;
  summary["seed"] = c.dem.seed;
  summary["status"] = "running";
  summary["stages"] = nlohmann::json::array();
  RunContext ctx;
  ctx.dir = dir;
  ctx.summary = &summary;
  ctx.threads = threads;

  DemScene scene(c.dem);
  raise_test_interrupt("setup");
  if (restart) {
    scene.load(*restart);
    summary["restarted_from"] = o.restart;
    summary["stages"] = nlohmann::json::parse(restart->text("stages_summary"));
    restart.reset();
    log.info("restarted from " + o.restart + " at stage " + std::to_string(first_stage));
  } else {
    scene.build();
  }
  setup.reset();  // from here on a signal is polled after a complete step and checkpointed

  // The resolved case: every key read, defaults filled in, and how this run was made.
  std::string header = "# softsand " + std::string(version_string()) + ", commit " + git_commit() + "\n# threads: " +
                       std::to_string(threads) + ", seed: " + std::to_string(c.dem.seed) + "\n# from: " +
                       o.case_file + "\n";
  for (const auto& s : o.overrides) header += "# --set " + s + "\n";
  if (!o.restart.empty()) header += "# --restart " + o.restart + "\n";
  write_file_atomic(dir / "case.resolved.yaml", header + c.file.resolved_yaml());
  log.info(scene.dt_report());

  auto checkpoint = [&](const fs::path& path, std::size_t next_stage) {
    Checkpoint ck;
    scene.save(ck);
    ck.put_text("case_name", c.dem.name);
    ck.put_text("case_resolved", c.file.resolved_yaml());
    ck.put_scalar_int("stage_index", static_cast<std::int64_t>(next_stage));
    ck.put_text("stages_summary", summary["stages"].dump());
    put_fingerprint(ck, c.file.resolved_yaml());
    ck.save(path);
  };
  auto finish = [&](const std::string& status, const std::string& message) {
    summary["status"] = status;
    if (!message.empty()) summary["message"] = message;
    summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    summary["steps"] = scene.system().step_count();
    summary["simulated_time_s"] = scene.system().time();
    summary["dt_s"] = scene.dt();
    summary["peak_rss_mib"] = peak_rss_mib();  // so far, checkpoints included
    summary["cpu_time_s"] = process_cpu_s() - cpu_start;  // this run's, like wall_time_s
    ctx.flush_summary();
    log.end_progress();
  };

  std::size_t k = first_stage;
  try {
    for (; k < last_stage; ++k) {
      nlohmann::json entry = scene.run_stage(k, ctx);
      summary["stages"].push_back(entry);
      if (c.dem.stages[k].checkpoint) {
        const fs::path ck = dir / ("checkpoint_" + c.dem.stages[k].name + ".h5");
        checkpoint(ck, k + 1);
        log.info("checkpoint " + ck.string());
      }
      finish("running", "");
      // A signal during the stage's last step: the stage is complete; stop before the next.
      if (k + 1 < last_stage && interrupt_requested()) {
        ++k;
        throw Interrupted{};
      }
    }
  } catch (const Interrupted&) {
    const fs::path ck = dir / "checkpoint_interrupted.h5";
    try {
      checkpoint(ck, k);
    } catch (const std::exception& e) {
      finish("failed", std::string("interrupted, and the checkpoint could not be written: ") + e.what());
      log.file_only(std::string("error: ") + e.what());
      log.close_file();
      throw;
    }
    finish("interrupted", "stopped by a signal " + std::string(scene.stage_active() ? "during" : "before") +
                              " stage '" + c.dem.stages[k].name + "'; continue with --restart " + ck.string());
    log.info("interrupted; checkpoint written to " + ck.string());
    return static_cast<int>(ExitCode::interrupted);
  } catch (const InstabilityError& e) {
    finish("unstable", e.what());
    log.file_only(std::string("numerical instability: ") + e.what());
    log.close_file();
    throw;
  } catch (const std::exception& e) {
    finish("failed", e.what());
    log.file_only(std::string("error: ") + e.what());
    log.close_file();
    throw;
  }
  finish(last_stage == scene.stage_count() ? "completed" : "stopped_after_stage", "");
  plot_stress_strain(dir, c.dem.name);
  log.info("run completed in " + std::to_string(summary["wall_time_s"].get<double>()) + " s; results in " +
           dir.string());
  log.close_file();
  return 0;
}

}  // namespace softsand::app
