// Input the executable must refuse up front: `check` and `run` refuse the
// same things with exit code 2 and a message naming the file, the key and the allowed range;
// names that become paths, top-level keys, absurd values, files that are not case or particle
// files, sweeps that fail or point at themselves.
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

// SOFTSAND_TEST_EXE runs these tests against another build (e.g. main's, to see them fail).
const std::string kExe = std::getenv("SOFTSAND_TEST_EXE") ? std::getenv("SOFTSAND_TEST_EXE") : SOFTSAND_EXE;
const fs::path kSrc = SOFTSAND_SOURCE;
const fs::path kMini = kSrc / "tests" / "cases" / "ucs_mini.yaml";
const fs::path kFluidMini = kSrc / "tests" / "cases" / "heleshaw_mini.yaml";

using softsand::test::quote;
using softsand::test::Result;
using softsand::test::shell;
using softsand::test::slurp;

Result run(const std::string& args) { return softsand::test::run_program(kExe, args); }
fs::path scratch(const std::string& name) { return softsand::test::scratch("softsand_input_", name); }

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string mini() { return quote(kMini.string()); }

// `check` and `run` (in a scratch working directory, so that a default run folder would land
// there) must both refuse with exit 2; returns check's output.
std::string both_refuse(const std::string& case_and_args, const std::string& tag) {
  const Result c = run("check " + case_and_args);
  INFO(tag, ": check: ", c.output);
  CHECK(c.code == 2);
  const fs::path cwd = scratch("cwd_" + tag);
  const Result r = shell("cd " + quote(cwd.string()) + " && " + quote(kExe) + " run " + case_and_args);
  INFO(tag, ": run: ", r.output);
  CHECK(r.code == 2);
  CHECK(fs::is_empty(cwd));  // nothing written: no runs/ folder, nothing outside it
  return c.output;
}

}  // namespace

TEST_CASE("input: case and stage names are single safe path components") {
  std::string o = both_refuse(mini() + " --set name=../../x", "dotdot");
  CHECK(has(o, "--set name"));
  CHECK(has(o, "not a valid name"));
  both_refuse(mini() + " --set name=" + std::string(300, 'a'), "long");
  both_refuse(mini() + " --set name=.hidden", "dot");
  const fs::path d = scratch("names");
  std::string t = slurp(kMini);
  t.replace(t.find("name: ucs_mini"), 14, "name: \"ucs\\nmini\"");
  write(d / "newline.yaml", t);
  o = both_refuse(quote((d / "newline.yaml").string()), "newline");
  CHECK(has(o, "newline.yaml:2:"));
  o = both_refuse(mini() + " --set stages.0.name=a/b", "slash");
  CHECK(has(o, "stages[0].name"));
  o = both_refuse(mini() + " --set stages.1.name=compact", "duplicate");
  CHECK(has(o, "stages[1].name"));
  CHECK(has(o, "used twice"));
  CHECK(run("check " + mini() + " --set name=ucs_mini-2.b").code == 0);
}

TEST_CASE("input: top-level keys are checked like nested ones") {
  const fs::path d = scratch("top");
  const std::string good = slurp(kMini);
  write(d / "sed.yaml", good + "sed: 1\n");
  std::string o = both_refuse(quote((d / "sed.yaml").string()), "sed");
  CHECK(has(o, "sed.yaml:"));
  CHECK(has(o, "did you mean 'seed'"));
  write(d / "dup.yaml", good + "seed: 4\n");
  o = both_refuse(quote((d / "dup.yaml").string()), "dupkey");
  CHECK(has(o, "given twice"));
  o = both_refuse(mini() + " --set foo=1", "setfoo");
  CHECK(has(o, "foo"));
  CHECK(has(o, "unknown key"));
}

TEST_CASE("input: --set with an empty value or an empty key component is refused") {
  std::string o = both_refuse(mini() + " --set seed=", "emptyvalue");
  CHECK(has(o, "empty"));
  both_refuse(mini() + " --set seed.=3", "trailingdot");
  both_refuse(mini() + " --set .seed=3", "leadingdot");
}

TEST_CASE("input: absurd values are refused with the key and the allowed range") {
  std::string o = both_refuse(mini() + " --set time.mode=fixed --set time.dt=1e-300", "dt");
  CHECK(has(o, "time.dt"));
  CHECK(has(o, "1e-12"));
  o = both_refuse(mini() + " --set time.impact_speed=1e-300", "impact");
  CHECK(has(o, "time.impact_speed"));
  CHECK(has(o, "outside the valid range"));
  o = both_refuse(quote(kFluidMini.string()) + " --set fluid.viscosity=1e300", "viscosity");
  CHECK(has(o, "fluid.viscosity"));
  CHECK(has(o, "[1e-07, 10000]"));
  o = both_refuse(mini() + " --set seed=1e400", "overflow");
  CHECK(has(o, "overflows"));
  o = both_refuse(mini() + " --set materials.0.young=1e400Pa", "overflow_unit");
  CHECK(has(o, "overflows"));
  o = both_refuse(mini() + " --threads 1000", "threads");
  CHECK(has(o, "--threads"));
  CHECK(has(o, "[1, "));
  o = both_refuse(mini() + " --set stages.4.strain_wall=lid", "strainwall");
  CHECK(has(o, "stages[4].strain_wall"));
  CHECK(has(o, "'lid' is not a wall"));
}

TEST_CASE("input: the PSM solid collision is one of three names - a misspelt one is refused with the choices") {
  std::string o = both_refuse(quote(kFluidMini.string()) + " --set fluid.solid_collision=bounce_back", "solidcoll");
  CHECK(has(o, "fluid.solid_collision"));
  CHECK(has(o, "solid_equilibrium_bounce_back"));
  const Result r = run("check " + quote(kFluidMini.string()) + " --set fluid.solid_collision=superposition");
  INFO(r.output);
  CHECK(r.code == 0);
}

TEST_CASE("input: a lattice that cannot fit in memory or overflows its cell count is refused") {
  std::string o = both_refuse(quote(kFluidMini.string()) + " --set fluid.lattice.spacing=0.3um", "lattice_mem");
  CHECK(has(o, "fluid.lattice.spacing"));
  CHECK(has(o, "MiB"));
  CHECK(has(o, "memory"));
  o = both_refuse(quote(kFluidMini.string()) + " --set fluid.lattice.spacing=1e-9", "lattice_overflow");
  CHECK(has(o, "fluid.lattice.spacing"));
  CHECK(has(o, "per axis"));
}

TEST_CASE("input: case files that are directories, devices or missing") {
  const fs::path d = scratch("files");
  Result r = run("check " + quote(d.string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "is a directory"));
  r = run("check /dev/zero");  // would grow without end if read
  CHECK(r.code == 2);
  CHECK(has(r.output, "not a regular file"));
  r = run("run /dev/zero --out " + quote((d / "o").string()));
  CHECK(r.code == 2);
  CHECK(!fs::exists(d / "o"));
}

TEST_CASE("input: particle files are read relative to the case file and bad ones exit 2 naming the key") {
  const fs::path d = scratch("particles");
  fs::create_directories(d / "case");
  std::string t = slurp(kMini);
  const auto b = t.find("particles:"), e = t.find("walls:");
  t.replace(b, e - b, "particles: {file: grains.csv}\n");
  write(d / "case" / "c.yaml", t);
  // Missing: an input error (2) naming the key, the case and where it looked.
  Result r = shell("cd " + quote(d.string()) + " && " + quote(kExe) + " check case/c.yaml");
  CHECK(r.code == 2);
  CHECK(has(r.output, "c.yaml:"));
  CHECK(has(r.output, "particles.file"));
  CHECK(has(r.output, (d / "case" / "grains.csv").string()));
  // Found next to the case from another working directory.
  write(d / "case" / "grains.csv", "id,type,x,y,z,radius\n0,0,0,0,1e-3,5e-4\n1,0,2e-3,0,1e-3,5e-4\n");
  r = shell("cd " + quote(d.string()) + " && " + quote(kExe) + " check case/c.yaml");
  INFO(r.output);
  CHECK(r.code == 0);
  // Coincident grains: refused with both named, not a blow-up later.
  write(d / "case" / "grains.csv", "id,type,x,y,z,radius\n0,0,0,0,1e-3,5e-4\n1,0,2e-3,0,1e-3,5e-4\n"
                                   "7,0,0,0,1e-3,5e-4\n");
  r = run("check " + quote((d / "case" / "c.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "grains 0 and 7"));
  // A directory named as the particle file.
  fs::remove(d / "case" / "grains.csv");
  fs::create_directories(d / "case" / "grains.csv");
  r = run("check " + quote((d / "case" / "c.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "is a directory"));
}

TEST_CASE("input: a warning is printed with one prefix") {
  // A fixed step above the recommended one but below the stability limit is run with a warning.
  Result r = run("check " + mini() + " --set time.mode=fixed --set time.dt=2e-6");
  INFO(r.output);
  REQUIRE(r.code == 0);
  CHECK(has(r.output, "warning: "));
  CHECK(!has(r.output, "warning: warning:"));
}

TEST_CASE("sweep: a sweep file naming itself or another sweep is refused, not a crash") {
  const fs::path d = scratch("sweep_cycle");
  const std::string body =
      "lateral_force: {key: stages.0.walls.0.servo.force, values: [0.4 N]}\n"
      "cohesion: {key: stages.1.cohesion, values: [0 Pa]}\nmeasure_stage: core\nresult_stage: compress\n";
  write(d / "self.yaml", "name: s\ncase: self.yaml\n" + body);
  Result r = run("check " + quote((d / "self.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "self.yaml:2:"));
  write(d / "a.yaml", "name: a\ncase: b.yaml\n" + body);
  write(d / "b.yaml", "name: b\ncase: a.yaml\n" + body);
  r = run("check " + quote((d / "a.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "sweep file, not a case file"));
}

TEST_CASE("sweep: an unknown measure_stage is an input error before any run") {
  const fs::path d = scratch("sweep_stage");
  std::string t = slurp(kSrc / "tests" / "cases" / "ucs_mini_sweep.yaml");
  t.replace(t.find("case: ucs_mini.yaml"), 19, "case: " + kMini.string());
  t.replace(t.find("measure_stage: core"), 19, "measure_stage: cores");
  write(d / "s.yaml", t);
  Result r = run("check " + quote((d / "s.yaml").string()));
  CHECK(r.code == 2);
  CHECK(has(r.output, "measure_stage"));
  CHECK(has(r.output, "'cores' is not a stage"));
  r = run("sweep " + quote((d / "s.yaml").string()) + " --out " + quote((d / "out").string()));
  CHECK(r.code == 2);
  CHECK(!fs::exists(d / "out"));
}

TEST_CASE("sweep: a sweep whose runs failed exits non-zero and names them") {
  const fs::path d = scratch("sweep_fail");
  // The compaction cannot become static within 1 ms (min_time is 10 ms): the preparation fails.
  Result r = run("sweep " + quote((kSrc / "tests" / "cases" / "ucs_mini_sweep.yaml").string()) +
                 " --set stages.0.until.max_time=0.001 --out " + quote((d / "out").string()));
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(has(r.output, "1 run(s) failed"));
  CHECK(has(r.output, "prep_F0"));
}

TEST_CASE("input: a monolayer of grains runs to the end and reports its packing fraction") {
  // The end-of-stage bulk box is the grains' box shrunk by a radius; a pack one grain thick
  // made it empty, and the run stopped after its stage with "box region needs hi > lo".
  const fs::path d = scratch("monolayer");
  std::string yaml = slurp(kSrc / "tests" / "cases" / "shapes_b.yaml");
  const std::string from = "name: shapes_b";
  REQUIRE(yaml.find(from) != std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "name: monolayer");
  std::ofstream(d / "case.yaml") << yaml;
  std::ofstream(d / "shapes_b.csv") << "id,type,x,y,z,radius\n"
                                       "0,0,-0.001,-0.001,0.0006,0.0005\n1,0,0.001,-0.001,0.0006,0.0005\n"
                                       "2,0,-0.001,0.001,0.0006,0.0005\n3,0,0.001,0.001,0.0006,0.0005\n";
  const Result r = run("run " + quote((d / "case.yaml").string()) + " --out " + quote((d / "run").string()));
  CAPTURE(r.output);
  REQUIRE(r.code == 0);
  const std::string summary = slurp(d / "run" / "summary.json");
  CHECK(summary.find("\"phi\"") != std::string::npos);
  CHECK(summary.find("\"status\": \"completed\"") != std::string::npos);
  fs::remove_all(d);
}
