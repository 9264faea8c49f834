#pragma once
// What the two sweeps of `softsand sweep` share: running one case invocation inside the
// sweep (its failures become a status, so the sweep goes on), reading back a run's
// summary, and the sweep folder itself (a new one, or with --resume an earlier one whose
// finished runs are kept).
#include "apps/cli.hpp"
#include "core/config.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace softsand::app {

// The keys both sweeps read (one reading, so the key reference has one text for each).
struct SweepCommonKeys {
  std::string name, case_file;  // case_file: relative to the working folder
  std::string case_as_written;  // the `case` value, for messages
  std::string cohesion_key;
  std::vector<double> cohesions;
  long long shared_stages = 1;
  std::string measure_stage, result_stage;
};
SweepCommonKeys read_common_sweep_keys(ConfigNode& root, const std::string& sweep_file);

// A number as the sweep writes it into --set values and labels (10 significant digits,
// so that distinct values of a sweep file never share a --set text).
std::string sweep_number(double v);

// The entry of stage `name` in a run's summary.json (nullptr when absent).
const nlohmann::json* find_stage(const nlohmann::json& summary, const std::string& name);

// A run folder's summary.json, or an empty document when it is absent or unreadable.
nlohmann::json read_summary(const std::filesystem::path& dir);

// Runs one case invocation: "ok", "interrupted", "unstable" or "failed".
std::string run_one(Options o, int threads);

// A run of the sweep, to be run or, with --resume, kept when it has already finished
// (its summary says `finished_status`): then `run_or_keep` does not run it again. A run
// folder of an earlier attempt that did not finish is replaced (it holds the marker, so
// only softsand's own files go).
std::string run_or_keep(Options o, int threads, bool resume, const std::string& finished_status);

// The exit code of a finished sweep: 0 when every run gave a result; otherwise the failed
// runs are logged and the code is instability (3) when one became unstable, else invalid
// input (2): a sweep whose runs failed must not look like a success to a script.
int finished_sweep_exit_code(const std::vector<std::string>& failed, bool any_unstable);

// Creates the sweep folder, or with `resume` checks that `dir` is an earlier sweep folder
// of softsand (it holds the marker) and keeps everything in it.
void prepare_sweep_folder(const std::filesystem::path& dir, const Options& o);

}  // namespace softsand::app
