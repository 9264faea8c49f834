// The softsand executable, end to end: exit codes, error messages for bad input, a full
// run of the miniature UCS case with all its outputs, refusal to overwrite, restart from a
// checkpoint (bitwise continuation), SIGINT handling (at an exact step), and the generated key reference.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");

#include "cli_test_util.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

const std::string kExe = SOFTSAND_EXE;
const fs::path kSrc = SOFTSAND_SOURCE;

using softsand::test::has;
using softsand::test::quote;
using softsand::test::Result;
using softsand::test::slurp;

Result run(const std::string& args) { return softsand::test::run_program(kExe, args); }
fs::path scratch(const std::string& name) { return softsand::test::scratch("softsand_cli_", name); }

const fs::path kMini = kSrc / "tests" / "cases" / "ucs_mini.yaml";

// The miniature case shortened for the CLI tests (the UCS test runs it in full).
std::string mini_args() {
  return quote(kMini.string()) + " --set stages.0.until.max_time=0.6";
}

}  // namespace

TEST_CASE("cli: --version, --help and usage errors") {
  Result v = run("--version");
  CHECK(v.code == 0);
  CHECK(has(v.output, "softsand"));
  CHECK(has(v.output, "commit"));
  Result h = run("--help");
  CHECK(h.code == 0);
  CHECK(has(h.output, "exit codes"));
  CHECK(run("run --help").code == 0);
  CHECK(run("check --help").code == 0);
  CHECK(run("frobnicate").code == 2);
  CHECK(run("run").code == 2);
  Result io = run("run " + quote(kMini.string()) + " --out /dev/null/run");
  CHECK(io.code == 4);  // I/O failure: the folder cannot be created
  CHECK(has(io.output, "/dev/null/run"));
  Result bad = run("run " + quote(kMini.string()) + " --threads zero");
  CHECK(bad.code == 2);
  CHECK(has(bad.output, "--threads"));
}

TEST_CASE("cli: check expects the pistons' travel of a measured compaction") {
  // heleshaw_paper's compaction ran 139,850 steps (0.326 s) before it was static
  // (/work/runs/hp2, README "softsand check's run time"); ucs_small's 88,450 (0.164 s) at the
  // automatic step, 36,800-39,850 with its adaptive one (seeds 1-3, docs/ucs/results.md). The
  // estimate takes the octagon's travel to a packing fraction of 0.64 at max_speed / 1.3, in
  // adaptive mode at the step's upper end (the pack is loose while the pistons travel).
  for (const auto& [name, measured] : {std::pair{"heleshaw_paper.yaml", 139850.0}, std::pair{"ucs_small.yaml", 37967.0}}) {
    const Result r = run("check " + quote((kSrc / "cases" / name).string()));
    REQUIRE(r.code == 0);
    const std::string key = "compact: until static";
    const std::size_t at = r.output.find(key);
    REQUIRE(at != std::string::npos);
    const std::size_t e = r.output.find("(expected ", at);
    REQUIRE(e != std::string::npos);
    const double expected = std::stod(r.output.substr(e + 10));
    MESSAGE(std::string(name) << ": compaction expected in " << expected << " steps, measured " << measured);
    CHECK(std::abs(expected / measured - 1) < 0.3);
  }
}

TEST_CASE("cli: check's step count for ucs_small's adaptive step is that of the measured runs") {
  // ucs_small (time.mode adaptive) ran 552,990 / 519,273 / 580,587 steps over seeds 1-3
  // (docs/ucs/results.md); 986,709 / 1,028,540 / 971,493 with `time.mode: auto`. check takes
  // each stage at the step of its own cohesion and servo stress.
  for (const auto& [mode, measured] : {std::pair{"adaptive", 550950.0}, std::pair{"auto", 995581.0}}) {
    const Result r = run("check " + quote((kSrc / "cases" / "ucs_small.yaml").string()) + " --set time.mode=" + mode);
    REQUIRE(r.code == 0);
    const std::size_t at = r.output.find("steps: expected ");
    REQUIRE(at != std::string::npos);
    const double expected = std::stod(r.output.substr(at + 16));
    MESSAGE(std::string(mode) << ": " << expected << " steps expected, " << measured << " measured");
    CHECK(std::abs(expected / measured - 1) < 0.15);
  }
}

TEST_CASE("cli: every case in cases/ passes check") {
  int checked = 0;
  for (const auto& e : fs::directory_iterator(kSrc / "cases")) {
    if (e.path().extension() != ".yaml") continue;
    Result r = run("check " + quote(e.path().string()));
    INFO(e.path().string(), "\n", r.output);
    CHECK(r.code == 0);
    CHECK(has(r.output, "check passed"));
    CHECK(has(r.output, "Rayleigh"));
    ++checked;
  }
  CHECK(checked >= 1);
}

TEST_CASE("cli: bad case files exit with code 2 and name file, line and key") {
  const fs::path d = scratch("bad");
  const std::string good = slurp(kMini);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(d / name, std::ios::binary) << text;
    return quote((d / name).string());
  };
  {
    std::string t = good;
    t.replace(t.find("friction: 0.7"), 13, "frictoin: 0.7");
    Result r = run("check " + write("typo.yaml", t));
    CHECK(r.code == 2);
    CHECK(has(r.output, "typo.yaml:5:"));
    CHECK(has(r.output, "materials[0].frictoin"));
    CHECK(has(r.output, "did you mean 'friction'"));
  }
  {
    std::string t = good;
    t.replace(t.find("young: 1e7 Pa"), 13, "young: 3 mm");
    Result r = run("check " + write("unit.yaml", t));
    CHECK(r.code == 2);
    CHECK(has(r.output, "materials[0].young"));
    CHECK(has(r.output, "expected a pressure (Pa)"));
  }
  {
    std::string t = good;
    t.replace(t.find("poisson: 0.15"), 13, "poisson: 0.65");
    Result r = run("check " + write("range.yaml", t));
    CHECK(r.code == 2);
    CHECK(has(r.output, "outside the valid range"));
  }
  CHECK(run("check " + write("empty.yaml", "")).code == 2);
  CHECK(run("check " + write("syntax.yaml", "name: [x\nmaterials: 1\n")).code == 2);
  CHECK(run("check " + write("binary.yaml", std::string("\x89PNG\r\n\x1a\n\0\0", 10))).code == 2);
  Result missing = run("check " + quote((d / "nope.yaml").string()));
  CHECK(missing.code == 2);
  CHECK(has(missing.output, "nope.yaml"));
  Result set = run("check " + quote(kMini.string()) + " --set materials.0.density=-1");
  CHECK(set.code == 2);
  CHECK(has(set.output, "--set materials[0].density"));
  Result neg = run("check " + quote(kMini.string()) + " --set particles.insert.diameter.min=-1mm");
  CHECK(neg.code == 2);
  Result cram = run("check " + quote(kMini.string()) + " --set particles.insert.count=40000");
  CHECK(cram.code == 2);  // cannot fit: a clear error, not an endless loop
}

TEST_CASE("cli: run writes every output, refuses to overwrite, and restarts exactly") {
  const fs::path d = scratch("run");
  Result r = run("run " + mini_args() + " --out " + quote((d / "a").string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  for (const char* f : {"case.resolved.yaml", "log.txt", "summary.json", "stress_strain.csv", "stage_compact.csv",
                        "particles.pvd", "walls.pvd", "checkpoint_core.h5", "checkpoint_compress.h5"})
    CHECK_MESSAGE(fs::exists(d / "a" / f), f);
  const std::string summary = slurp(d / "a" / "summary.json");
  CHECK(has(summary, "\"status\": \"completed\""));
  CHECK(has(summary, "\"ucs_pa\""));
  const std::string resolved = slurp(d / "a" / "case.resolved.yaml");
  CHECK(has(resolved, "commit"));
  CHECK(has(resolved, "max_overlap_ratio"));  // defaults are filled in
  for (const auto& e : fs::directory_iterator(d / "a")) CHECK(e.path().filename().string()[0] != '.');

  Result again = run("run " + mini_args() + " --out " + quote((d / "a").string()));
  CHECK(again.code == 2);
  CHECK(has(again.output, "already holds an earlier run"));

  Result b = run("run " + mini_args() + " --out " + quote((d / "b").string()) + " --restart " +
                 quote((d / "a" / "checkpoint_core.h5").string()));
  REQUIRE(b.code == 0);
  CHECK(slurp(d / "a" / "stress_strain.csv") == slurp(d / "b" / "stress_strain.csv"));

  // The resolved case is itself a valid case that gives the same run.
  Result c = run("check " + quote((d / "a" / "case.resolved.yaml").string()));
  CHECK(c.code == 0);
}

TEST_CASE("cli: SIGINT writes a checkpoint and exits with 130, and the restart completes the run") {
  // The interrupt at an exact step (the test-only trigger; a signal sets the same flag).
  const fs::path d = scratch("sigint");
  const std::string cmd = "SOFTSAND_TEST_INTERRUPT_AT=compact:1000 " + quote(kExe) + " run " + mini_args() +
                          " --out " + quote((d / "a").string()) + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  REQUIRE(fs::exists(d / "a" / "checkpoint_interrupted.h5"));
  CHECK(has(slurp(d / "a" / "summary.json"), "\"status\": \"interrupted\""));
  Result b = run("run " + mini_args() + " --out " + quote((d / "b").string()) + " --restart " +
                 quote((d / "a" / "checkpoint_interrupted.h5").string()));
  CHECK(b.code == 0);
  CHECK(has(slurp(d / "b" / "summary.json"), "\"status\": \"completed\""));
}

TEST_CASE("cli: docs/case_reference.md is what the loaders read") {
  std::string args = "keys";
  for (const fs::path& dir : {kSrc / "cases", kSrc / "tests" / "cases"})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".yaml") args.append(" ").append(quote(e.path().string()));
  Result r = run(args);
  REQUIRE(r.code == 0);
  const std::string doc = slurp(kSrc / "docs" / "case_reference.md");
  const auto table = doc.find("## case files");
  REQUIRE(table != std::string::npos);
  CHECK_MESSAGE(doc.substr(table) == r.output,
                "docs/case_reference.md is out of date: regenerate it with scripts/make_case_reference.sh");
}
