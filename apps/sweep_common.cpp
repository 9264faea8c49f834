#include "apps/sweep_common.hpp"

#include "apps/run_folder.hpp"
#include "apps/runner.hpp"
#include "core/error.hpp"
#include "core/log.hpp"

#include <cstdio>
#include <fstream>

namespace softsand::app {

namespace fs = std::filesystem;

SweepCommonKeys read_common_sweep_keys(ConfigNode& r, const std::string& file) {
  SweepCommonKeys k;
  k.name = r.name("name", "sweep", "name of the sweep (output folder)");
  const std::string rel = r.text("case", "the case file that is swept (relative to this file)");
  k.case_file = (fs::path(file).parent_path() / rel).string();
  k.case_as_written = rel;
  std::error_code ec;
  if (fs::equivalent(k.case_file, file, ec))
    r.fail("case", "'" + rel + "' is this sweep file itself; a sweep's case must be a case file");
  ConfigNode c = r.child("cohesion", "the cohesion values");
  k.cohesion_key = c.text("key", "key path of the cementation stage's cohesion (as for --set)");
  k.cohesions = c.quantity_list("values", dim::pressure, Range::non_negative(), "cohesion energy densities Ch");
  c.finish();
  k.shared_stages = r.integer("shared_stages", 1, Range::at_least(0),
                              "leading stages run once and continued by several runs (UCS study: once per "
                              "force, for every cohesion; fracture study: the preparation, once per cohesion, "
                              "for every inlet pressure)");
  k.measure_stage = r.text("measure_stage", "stage whose final measurements give phi, z_c, Phi_c and Sigma");
  k.result_stage = r.text("result_stage", "stage whose result the sweep reports (UCS study: its peak axial "
                                          "stress is the UCS; fracture study: the injection)");
  return k;
}

std::string sweep_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

const nlohmann::json* find_stage(const nlohmann::json& summary, const std::string& name) {
  if (!summary.contains("stages")) return nullptr;
  for (const auto& st : summary["stages"])
    if (st.value("name", "") == name) return &st;
  return nullptr;
}

nlohmann::json read_summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  if (!in) return {};
  try {
    return nlohmann::json::parse(in);
  } catch (...) {
    return {};
  }
}

std::string run_one(Options o, int threads) {
  try {
    const int rc = run_case(o, threads);
    if (rc == static_cast<int>(ExitCode::interrupted)) return "interrupted";
    return rc == 0 ? "ok" : "failed";
  } catch (const InstabilityError& e) {
    Log::get().warn(std::string("run became unstable: ") + e.what());
    return "unstable";
  } catch (const InputError& e) {
    Log::get().warn(std::string("run failed: ") + e.what());
    return "failed";
  }
}

std::string run_or_keep(Options o, int threads, bool resume, const std::string& finished_status) {
  const fs::path dir(o.out_dir);
  if (resume && fs::exists(dir)) {
    if (read_summary(dir).value("status", "") == finished_status) {
      Log::get().info("sweep: kept the finished run " + dir.string());
      return "ok";
    }
    o.overwrite = true;  // an unfinished earlier attempt: run it again
  }
  return run_one(o, threads);
}

int finished_sweep_exit_code(const std::vector<std::string>& failed, bool any_unstable) {
  if (failed.empty()) return 0;
  std::string m = "sweep: " + std::to_string(failed.size()) + " run(s) failed:";
  for (const std::string& f : failed) m += "\n  " + f;
  Log::get().warn(m);
  return static_cast<int>(any_unstable ? ExitCode::instability : ExitCode::invalid_input);
}

void prepare_sweep_folder(const fs::path& dir, const Options& o) {
  if (!o.resume) {
    prepare_run_folder(dir, o.overwrite, {o.case_file});
    return;
  }
  if (o.overwrite) throw InputError("--resume keeps the finished runs of a sweep and --overwrite deletes them: give one");
  std::error_code ec;
  if (!fs::is_regular_file(dir / kRunFolderMarker, ec))
    throw InputError("--resume: " + dir.string() + " is not a softsand sweep folder (no " + kRunFolderMarker +
                     "); give the --out of the sweep to continue");
}

}  // namespace softsand::app
