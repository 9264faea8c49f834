// `softsand sweep` on a fracture study (apps/sweep_heleshaw.*): the force correction towards
// equal Sigma, input errors, and the miniature sweep end to end (one preparation shared by
// two pressures, a resume after an interrupt that keeps the finished runs, the table, the
// montage), through the executable.
#include "apps/sweep_heleshaw.hpp"
#include "cli_test_util.hpp"

#include <doctest/doctest.h>
TEST_SUITE_BEGIN("apps");

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace softsand::test;

namespace {

const fs::path kSrc = SOFTSAND_SOURCE;
const fs::path kMiniSweep = kSrc / "tests" / "cases" / "heleshaw_mini_sweep.yaml";
const fs::path kMini = kSrc / "tests" / "cases" / "heleshaw_mini.yaml";

Result run(const std::string& args, const std::string& env = "") { return run_program(SOFTSAND_EXE, args, env); }

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// The rows of a CSV file as maps from column to value.
std::vector<std::vector<std::pair<std::string, double>>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> cols;
  std::vector<std::vector<std::pair<std::string, double>>> rows;
  if (!std::getline(in, line)) return rows;
  std::stringstream h(line);
  for (std::string c; std::getline(h, c, ',');) cols.push_back(c);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::pair<std::string, double>> row;
    std::size_t k = 0;
    for (std::string v; std::getline(ss, v, ',') && k < cols.size(); ++k) row.emplace_back(cols[k], std::stod(v));
    rows.push_back(row);
  }
  return rows;
}

double at(const std::vector<std::pair<std::string, double>>& row, const std::string& col) {
  for (const auto& [c, v] : row)
    if (c == col) return v;
  FAIL("no column " << col);
  return 0;
}

std::string sweep_body(const std::string& extra) {
  return "name: s\ncase: " + kMini.string() +
         "\ncohesion: {key: stages.1.cohesion, values: [1e5 Pa]}\n"
         "inlet_pressure: {key: stages.3.pressures.0.value, values: [1 kPa]}\n"
         "shared_stages: 3\nmeasure_stage: fix\nresult_stage: inject\n" +
         extra;
}

}  // namespace

TEST_CASE("sweep: the piston force towards equal Sigma is proportional, then a secant, and bounded" *
          doctest::test_suite("unit")) {
  using softsand::app::next_equal_sigma_force;
  // One point: Sigma proportional to the force.
  CHECK(next_equal_sigma_force({0.1}, {5e3}, 1e4) == doctest::Approx(0.2));
  // Two points: the secant through them (Sigma = 1e3 + 4e4 F reaches 1e4 at F = 0.225).
  CHECK(next_equal_sigma_force({0.1, 0.2}, {5e3, 9e3}, 1e4) == doctest::Approx(0.225));
  // A slope of the wrong sign (noise): back to the proportional step from the last point.
  CHECK(next_equal_sigma_force({0.1, 0.2}, {9e3, 8e3}, 1e4) == doctest::Approx(0.2 * 1e4 / 8e3));
  // Never more than 4x or less than 1/4 of the last force.
  CHECK(next_equal_sigma_force({0.1}, {10.0}, 1e4) == doctest::Approx(0.4));
  CHECK(next_equal_sigma_force({0.1}, {1e8}, 1e4) == doctest::Approx(0.025));
  CHECK(next_equal_sigma_force({0.1}, {0.0}, 1e4) == doctest::Approx(0.2));
}

TEST_CASE("sweep: a fracture sweep's input errors name the file and key and run nothing") {
  const fs::path d = scratch("softsand_", "hs_sweep_input");
  write(d / "pre.yaml", sweep_body("").replace(sweep_body("").find("result_stage: inject"), 20, "result_stage: fix"));
  Result r = run("sweep " + quote((d / "pre.yaml").string()) + " --out " + quote((d / "out").string()));
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(has(r.output, "pre.yaml:"));
  CHECK(has(r.output, "must come after the preparation"));
  CHECK(!fs::exists(d / "out"));
  write(d / "twice.yaml", sweep_body("").replace(sweep_body("").find("[1 kPa]"), 7, "[1 kPa, 1000 Pa]"));
  r = run("check " + quote((d / "twice.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "inlet_pressure"));
  CHECK(has(r.output, "listed twice"));
  write(d / "eq.yaml", sweep_body("equal_sigma: {target: 8 kPa, force_key: stages.0.walls.0.servo.force}\n"));
  r = run("check " + quote((d / "eq.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "first_force"));
  // --resume needs an earlier sweep folder, and does not go with --overwrite.
  r = run("sweep " + quote(kMiniSweep.string()) + " --resume --out " + quote((d / "none").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "not a softsand sweep folder"));
  r = run("sweep " + quote(kMiniSweep.string()) + " --resume --overwrite --out " + quote((d / "none").string()));
  CHECK(r.code == 2);
  r = run("run " + quote(kMini.string()) + " --resume");
  CHECK(r.code == 2);
  // check on a fracture sweep checks its case at the first values.
  r = run("check " + quote(kMiniSweep.string()));
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(has(r.output, "1 cohesions x 2 inlet pressures"));
}

TEST_CASE("sweep: equal Sigma repeats the preparation with a corrected force until Sigma is the target") {
  const fs::path d = scratch("softsand_", "hs_sweep_sigma");
  // The miniature gives Sigma ~ 13 kPa at 0.1 N: a target of twice that needs a second try.
  write(d / "eq.yaml", sweep_body("equal_sigma: {target: 26 kPa, force_key: stages.0.walls.0.servo.force, "
                                  "first_force: 0.1 N, tolerance: 0.1, max_preparations: 3}\n"));
  Result r = run("sweep " + quote((d / "eq.yaml").string()) + " --threads 2 --set stages.3.until.time=0.002s --out " +
                 quote((d / "out").string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  CHECK(fs::exists(d / "out" / "prep_Ch0_try0" / "checkpoint_fix.h5"));
  CHECK(fs::exists(d / "out" / "prep_Ch0_try1"));
  const auto rows = read_csv(d / "out" / "sweep.csv");
  REQUIRE(rows.size() == 1);
  CHECK(at(rows[0], "sigma_converged") == 1);
  CHECK(at(rows[0], "sigma_pa") == doctest::Approx(26e3).epsilon(0.1));
  CHECK(at(rows[0], "lateral_force_n") > 0.1);  // the corrected force, not the first one
  CHECK(at(rows[0], "ok") == 1);
}

TEST_CASE("sweep: the miniature fracture sweep shares its preparation, resumes after an interrupt, draws the montage") {
  // gnuplot draws the montage; scripts/setup.sh installs it, so its absence fails here.
  REQUIRE_MESSAGE(shell("command -v gnuplot").code == 0, "gnuplot is missing (scripts/setup.sh installs it)");
  const fs::path d = scratch("softsand_", "hs_sweep_mini");
  const fs::path out = d / "out";
  const std::string args = "sweep " + quote(kMiniSweep.string()) + " --threads 2 --out " + quote(out.string());
  // Interrupted during the first injection (the deterministic test trigger, not a timer).
  Result r = run(args, "SOFTSAND_TEST_INTERRUPT_AT=inject:200");
  INFO(r.output);
  REQUIRE(r.code == 130);
  CHECK(has(r.output, "--resume"));
  const std::string prep_summary = slurp(out / "prep_Ch0" / "summary.json");
  REQUIRE(has(prep_summary, "stopped_after_stage"));
  CHECK(has(slurp(out / "inject_Ch0_p0" / "summary.json"), "interrupted"));

  r = run(args + " --resume");
  INFO(r.output);
  REQUIRE(r.code == 0);
  CHECK(has(r.output, "kept the finished run " + (out / "prep_Ch0").string()));
  CHECK(slurp(out / "prep_Ch0" / "summary.json") == prep_summary);  // not run again
  const auto rows = read_csv(out / "sweep.csv");
  REQUIRE(rows.size() == 2);
  for (const auto& row : rows) {
    CHECK(at(row, "ok") == 1);
    CHECK(at(row, "sigma_pa") > 0);
    CHECK(at(row, "p_over_sigma") == doctest::Approx(at(row, "inlet_pressure_pa") / at(row, "sigma_pa")));
  }
  // Far less opens at 1 kPa than at 10 kPa, and at 10 kPa the opened region has an area; its
  // reach past the inlet and its tips come and go with round-off (the miniature is chaotic,
  // see test_heleshaw.cpp), so only their consistency is asked: tips only with a reach.
  CHECK(at(rows[0], "inlet_pressure_pa") == 1000);
  CHECK(std::abs(at(rows[0], "fracture_area_cells")) * 3 < at(rows[1], "fracture_area_cells"));
  CHECK(at(rows[1], "fracture_area_cells") > 0);
  CHECK(at(rows[1], "fracture_radial_reach") >= 0);
  CHECK((at(rows[1], "fracture_tips") == 0) == (at(rows[1], "fracture_radial_reach") == 0));
  CHECK(fs::file_size(out / "fracture_montage.png") > 1000);
  CHECK(fs::exists(out / "fracture_area_cells_vs_p_over_sigma.png"));
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "sweep.json"));
  CHECK(j["runs"].size() == 2);
  // Each run's CPU time is its own, not that of the sweep's process so far (the second
  // injection ran after the first in the same process): its injection stage's CPU time plus
  // at most 2 threads' worth of the rest of its wall time (set-up, checkpoint, outputs).
  const nlohmann::json second = nlohmann::json::parse(slurp(out / "inject_Ch0_p1" / "summary.json"));
  const nlohmann::json& inject = second["stages"].back();
  REQUIRE(inject["name"] == "inject");
  const double cpu = second["cpu_time_s"], rest_wall = second["wall_time_s"].get<double>() - inject["wall_time_s"].get<double>();
  CHECK(cpu >= inject["cpu_time_s"].get<double>());
  CHECK(cpu <= inject["cpu_time_s"].get<double>() + 2 * rest_wall + 0.2);
}

TEST_SUITE_END();
