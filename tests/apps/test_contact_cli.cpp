// The contact-law slots and the time-step policy through the program: `contact:` selects the
// laws (an unknown name and a cohesion without a cohesion law are refused with exit 2), and a
// fixed dt above the estimated limit is refused naming what the limit assumes and the keys
// that change it, or run with a warning under time.policy: warn.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("apps");

#include "cli_test_util.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kExe = std::getenv("SOFTSAND_TEST_EXE") ? std::getenv("SOFTSAND_TEST_EXE") : SOFTSAND_EXE;
const fs::path kSrc = SOFTSAND_SOURCE;

using softsand::test::has;
using softsand::test::quote;
using softsand::test::Result;

Result run(const std::string& args) { return softsand::test::run_program(kExe, args); }
std::string mini() { return quote((kSrc / "tests" / "cases" / "ucs_mini.yaml").string()); }
std::string slots() { return quote((kSrc / "tests" / "cases" / "contact_slots.yaml").string()); }

}  // namespace

TEST_CASE("time step: a fixed dt above the limit is refused with its assumptions and the keys to change") {
  const Result r = run("check " + mini() + " --set time.mode=fixed --set time.dt=1e-4");
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(has(r.output, "above the estimated stability limit"));
  CHECK(has(r.output, "contacts per grain at a typical overlap of 23.62% of the mean radius"));
  CHECK(has(r.output, "damping ratios"));
  CHECK(has(r.output, "time.expected_overlap"));
  CHECK(has(r.output, "time.mode: adaptive"));
  CHECK(has(r.output, "time.policy: warn"));
}

TEST_CASE("time step: time.policy warn runs a fixed dt above the limit with a warning") {
  // 1.5x the refused limit's neighbourhood: check accepts it and says so once.
  const Result r = run("check " + mini() + " --set time.mode=fixed --set time.dt=1e-4 --set time.policy=warn");
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(has(r.output, "warning: time step 0.0001 s"));
  CHECK(has(r.output, "policy warn"));
  CHECK(!has(r.output, "warning: warning:"));
  // The same step below the limit gives no such warning.
  const Result ok = run("check " + mini() + " --set time.mode=fixed --set time.dt=1e-7 --set time.policy=warn");
  CHECK(ok.code == 0);
  CHECK(!has(ok.output, "policy warn"));
}

TEST_CASE("contact: the case file selects the slots, unknown laws and orphan cohesion are refused") {
  Result r = run("check " + slots());
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(has(r.output, "contact time (linear)"));
  r = run("check " + slots() + " --set contact.normal=hooke");
  CHECK(r.code == 2);
  CHECK(has(r.output, "contact_slots.yaml"));
  CHECK(has(r.output, "contact.normal"));
  CHECK(has(r.output, "hooke"));
  CHECK(has(r.output, "linear"));  // the allowed words
  r = run("check " + slots() + " --set pairs.0.materials=[0,2]");
  CHECK(r.code == 2);
  CHECK(has(r.output, "pairs[0].materials"));
  r = run("check " + slots() + " --set pairs.0.friction=-1");
  CHECK(r.code == 2);
  CHECK(has(r.output, "pairs[0].friction"));
  r = run("check " + slots() + " --set stages.0.cohesion=1e5Pa");
  CHECK(r.code == 2);
  CHECK(has(r.output, "contact.cohesion: none"));
  // The default law with the paper's cohesion, but a linear normal law too soft for it.
  r = run("check " + mini() + " --set contact.normal=linear");
  CHECK(r.code == 2);
  CHECK(has(r.output, "too strong"));
  CHECK(has(r.output, "stages[1].cohesion"));
}

TEST_CASE("contact: a linear, rolling-resistant pour runs to the end") {
  const fs::path d = softsand::test::scratch("softsand_contact_", "pour");
  const Result r = run("run " + slots() + " --out " + quote((d / "out").string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  const std::string resolved = softsand::test::slurp(d / "out" / "case.resolved.yaml");
  CHECK(has(resolved, "rolling: cdt"));
  CHECK(has(resolved, "pairs:"));
  CHECK(fs::exists(d / "out" / "stage_pour.csv"));
  fs::remove_all(d);
}

TEST_SUITE_END();
