// Runs, interrupts, restarts and checkpoints, end to end through the executable: exact
// interrupts (SOFTSAND_TEST_INTERRUPT_AT, never a wall-clock delay) at a static end and a
// time end continue bit for bit; a restart refuses a case its checkpoint was not made with;
// a damaged checkpoint or one of another format is refused; a full disk while checkpointing exits 4 cleanly;
// --overwrite replaces only softsand's own run folders.
#include "apps/restart_check.hpp"
#include "apps/run_folder.hpp"
#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "dem/state_io.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");

#include "cli_test_util.hpp"
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using softsand::Checkpoint;

namespace {

using softsand::test::has;
using softsand::test::quote;
using softsand::test::Result;
using softsand::test::slurp;

// `env` is put before the command (e.g. "SOFTSAND_TEST_INTERRUPT_AT=compact:200").
Result run(const std::string& args, const std::string& env = "") {
  return softsand::test::run_program(SOFTSAND_EXE, args, env);
}

std::string at(const std::string& stage_step) { return "SOFTSAND_TEST_INTERRUPT_AT=" + stage_step; }

fs::path scratch(const std::string& name) { return softsand::test::scratch("softsand_restart_", name); }

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

const fs::path kSrc = SOFTSAND_SOURCE;
const std::string kMini = quote((kSrc / "tests" / "cases" / "ucs_mini.yaml").string());
const std::string kShort = kMini + " --set stages.0.until.max_time=0.6 --threads 2";

// The grains of a checkpoint, bit for bit.
softsand::dem::DemState grains(const fs::path& h5) {
  return softsand::dem::get_dem_state(Checkpoint::load(h5), "dem.");
}
void check_same_grains(const fs::path& a, const fs::path& b) {
  const auto x = grains(a), y = grains(b);
  CHECK(x.step == y.step);
  CHECK(x.id == y.id);
  CHECK(x.x == y.x);
  CHECK(x.v == y.v);
  CHECK(x.omega == y.omega);
  CHECK(x.contact_shear == y.contact_shear);
  CHECK(x.wall_origin == y.wall_origin);
}

}  // namespace

TEST_CASE("restart: interrupts at a static end and at a time end continue bit for bit") {
  const fs::path d = scratch("exact");
  // The reference, uninterrupted, up to the cut sample.
  Result ref = run("run " + kShort + " --until-stage core --out " + quote((d / "ref").string()));
  REQUIRE_MESSAGE(ref.code == 0, ref.output);
  for (const auto& e : fs::directory_iterator(d / "ref"))
    CHECK_MESSAGE(softsand::app::is_run_output(e.path().filename().string()), e.path());
  const nlohmann::json rs = summary(d / "ref");
  const long long compact_steps = rs["stages"][0]["steps"], unload_steps = rs["stages"][2]["steps"];
  REQUIRE(rs["stages"][0]["end_reason"] == "static");
  REQUIRE(rs["stages"][2]["end_reason"] == "time reached");
  // A loose pack compacting moves its grains by many skins: its lists are rebuilt, at most once a step.
  CHECK(rs["stages"][0]["dem_list_rebuilds"].get<long long>() > 0);
  CHECK(rs["stages"][0]["dem_list_rebuilds"].get<long long>() <= compact_steps);

  struct Cut {
    std::string name, where;
  };
  const Cut cuts[] = {{"record", "compact:300"},  // a record step in the middle of a static stage
                      {"static_end", "compact:" + std::to_string(compact_steps)},
                      {"time_end", "unload:" + std::to_string(unload_steps)}};
  for (const Cut& c : cuts) {
    INFO(c.name, " at ", c.where);
    const fs::path a = d / (c.name + "_a"), b = d / (c.name + "_b");
    Result r = run("run " + kShort + " --until-stage core --out " + quote(a.string()), at(c.where));
    REQUIRE_MESSAGE(r.code == 130, r.output);
    REQUIRE(fs::exists(a / "checkpoint_interrupted.h5"));
    CHECK(summary(a)["status"] == "interrupted");
    Result s = run("run " + kShort + " --until-stage core --out " + quote(b.string()) + " --restart " +
                   quote((a / "checkpoint_interrupted.h5").string()));
    REQUIRE_MESSAGE(s.code == 0, s.output);
    for (const char* f : {"stage_compact.csv", "stage_cement.csv", "stage_unload.csv", "stage_core.csv"})
      if (fs::exists(b / f)) CHECK_MESSAGE(slurp(b / f) == slurp(d / "ref" / f), f);
    CHECK(fs::exists(b / "stage_core.csv"));
    check_same_grains(b / "checkpoint_core.h5", d / "ref" / "checkpoint_core.h5");
    const nlohmann::json bs = summary(b);
    for (std::size_t k = 0; k < 4; ++k) CHECK(bs["stages"][k]["steps"] == rs["stages"][k]["steps"]);
  }

  // A restart from a stage already passed has nothing to run: refused, no folder.
  Result passed = run("run " + kShort + " --until-stage compact --out " + quote((d / "passed").string()) +
                      " --restart " + quote((d / "ref" / "checkpoint_cement.h5").string()));
  CHECK(passed.code == 2);
  CHECK(has(passed.output, "nothing is left to run"));
  CHECK_FALSE(fs::exists(d / "passed"));
  fs::remove_all(d);
}

TEST_CASE("restart: an interrupt after the peak of a strain stage continues the curve and the UCS bit for bit") {
  const fs::path d = scratch("strain");
  REQUIRE(run("run " + kShort + " --until-stage core --out " + quote((d / "prep").string())).code == 0);
  const std::string from = " --restart " + quote((d / "prep" / "checkpoint_core.h5").string());
  Result ref = run("run " + kShort + from + " --out " + quote((d / "ref").string()));
  REQUIRE_MESSAGE(ref.code == 0, ref.output);
  const nlohmann::json rs = summary(d / "ref")["stages"].back();
  REQUIRE(rs["end_reason"] == "strain reached");
  // Three quarters of the way, after the peak: the checkpoint must carry the peak so far.
  const long long steps = rs["steps"], cut = steps * 3 / 4;
  REQUIRE(rs["peak_time_s"].get<double>() < 0.7 * rs["simulated_time_s"].get<double>());
  Result a = run("run " + kShort + from + " --out " + quote((d / "a").string()), at("compress:" + std::to_string(cut)));
  REQUIRE_MESSAGE(a.code == 130, a.output);
  Result b = run("run " + kShort + " --restart " + quote((d / "a" / "checkpoint_interrupted.h5").string()) +
                 " --out " + quote((d / "b").string()));
  REQUIRE_MESSAGE(b.code == 0, b.output);
  CHECK(slurp(d / "b" / "stress_strain.csv") == slurp(d / "ref" / "stress_strain.csv"));
  const nlohmann::json bs = summary(d / "b")["stages"].back();
  for (const char* key : {"steps", "ucs_pa", "strain_at_peak", "peak_time_s", "final_strain", "simulated_time_s"})
    CHECK_MESSAGE(bs[key] == rs[key], key);
  check_same_grains(d / "b" / "checkpoint_compress.h5", d / "ref" / "checkpoint_compress.h5");
  fs::remove_all(d);
}

TEST_CASE("restart: a case the checkpoint was not made with is refused, naming the keys") {
  const fs::path d = scratch("fingerprint");
  REQUIRE(run("run " + kShort + " --out " + quote((d / "a").string()), at("compact:200")).code == 130);
  const std::string ck = quote((d / "a" / "checkpoint_interrupted.h5").string());
  struct Change {
    std::string set, key;
  };
  const Change refused[] = {{"time.dt=1e-7", "time.dt"},
                            {"materials.0.density=2000", "materials.0.density"},
                            {"materials.0.young=1e9", "materials.0.young"},
                            {"stages.0.walls.0.servo.force=1N", "stages.0.walls.0.servo.force"},
                            {"time.skin=0.1mm", "time.skin"}};
  for (const Change& c : refused) {
    Result r = run("run " + kShort + " --set " + c.set + " --restart " + ck + " --out " + quote((d / "x").string()));
    INFO(c.set, "\n", r.output);
    CHECK(r.code == 2);
    CHECK(has(r.output, c.key));
    CHECK_FALSE(fs::exists(d / "x"));
  }
  // Another case under the same name (heleshaw_mini as ucs_mini).
  Result other = run("run " + quote((kSrc / "tests" / "cases" / "heleshaw_mini.yaml").string()) +
                     " --set name=ucs_mini --restart " + ck + " --out " + quote((d / "x").string()));
  CHECK(other.code == 2);
  CHECK(has(other.output, "particles.insert.count"));
  Result name = run("run " + kShort + " --set name=other --restart " + ck + " --out " + quote((d / "x").string()));
  CHECK(name.code == 2);

  // What is safe to change: later stages, output intervals, watchdogs.
  const std::string yaml = slurp(d / "a" / "case.resolved.yaml");
  auto changed = [&](const std::string& from, const std::string& to) {
    std::string y = yaml;
    const auto p = y.find(from);
    REQUIRE(p != std::string::npos);
    return y.replace(p, from.size(), to);
  };
  using softsand::app::state_fingerprint;
  const auto base = state_fingerprint(yaml, 0, true, false);
  CHECK(state_fingerprint(changed("cohesion: 300000", "cohesion: 100000"), 0, true, false) == base);  // stage 1
  CHECK(state_fingerprint(changed("record_every: 0", "record_every: 0.01"), 0, true, false) == base);
  CHECK(state_fingerprint(changed("max_overlap_ratio: 0.7", "max_overlap_ratio: 0.5"), 0, true, false) == base);
  CHECK(state_fingerprint(changed("cohesion: 300000", "cohesion: 100000"), 1, true, false) != base);  // begun
  CHECK(state_fingerprint(changed("density: 2650", "density: 2651"), 0, true, false) != base);
  CHECK(state_fingerprint(changed("\nseed: 3", "\nseed: 4"), 0, true, false) != base);
  fs::remove_all(d);
}

TEST_CASE("restart: a damaged checkpoint is refused, never a silently different run") {
  const fs::path d = scratch("corrupt");
  REQUIRE(run("run " + kShort + " --out " + quote((d / "a").string()), at("compact:200")).code == 130);
  const fs::path good = d / "a" / "checkpoint_interrupted.h5";
  const std::string bytes = slurp(good);
  const Checkpoint original = Checkpoint::load(good);
  REQUIRE(bytes.size() > 1000);
  // 8 bytes flipped at 200 offsets spread over the whole file, header and trailer included:
  // every load is refused with InputError or gives the identical content.
  int refused = 0, identical = 0;
  const fs::path bad = d / "bad.h5";
  for (int k = 0; k < 200; ++k) {
    const std::size_t off = std::min(bytes.size() - 8, bytes.size() * static_cast<std::size_t>(k) / 199);
    std::string b = bytes;
    for (std::size_t i = off; i < off + 8; ++i) b[i] = static_cast<char>(~b[i]);
    std::ofstream(bad, std::ios::binary) << b;
    try {
      if (Checkpoint::load(bad) == original) ++identical;
      else FAIL("a damaged checkpoint loaded with a different content, offset " << off);
    } catch (const softsand::InputError& e) {
      ++refused;
    }
  }
  MESSAGE(refused << " damaged loads refused, " << identical << " identical");
  CHECK(refused + identical == 200);
  // Truncated: says so, through the executable (exit 2).
  std::ofstream(bad, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  Result t = run("run " + kShort + " --restart " + quote(bad.string()) + " --out " + quote((d / "t").string()));
  CHECK(t.code == 2);
  CHECK(has(t.output, "truncated or corrupt"));
  // Intact but of another format (1: before the named fields): refused, naming it, exit 2.
  Checkpoint other = original;
  other.put_scalar_int("checkpoint_format", 1);
  other.save(bad);
  Result f = run("run " + kShort + " --restart " + quote(bad.string()) + " --out " + quote((d / "f").string()));
  CHECK(f.code == 2);
  CHECK(has(f.output, "the checkpoint is of format 1"));
  CHECK_FALSE(fs::exists(d / "f"));
  fs::remove_all(d);
}

TEST_CASE("restart: a full disk while writing a checkpoint exits 4, leaves no temporary file, says failed") {
  const fs::path d = scratch("full");
  REQUIRE(run("run " + kShort + " --out " + quote((d / "sizes").string()), at("compact:200")).code == 130);
  // A file-size limit between the largest other file and the checkpoint: the checkpoint is
  // the first write that fails, as on a full disk (EFBIG instead of ENOSPC; SIGXFSZ ignored).
  std::uintmax_t other = 0;
  for (const auto& e : fs::directory_iterator(d / "sizes"))
    if (e.path().extension() != ".h5") other = std::max(other, fs::file_size(e.path()));
  const std::uintmax_t ck = fs::file_size(d / "sizes" / "checkpoint_interrupted.h5");
  REQUIRE(other + 4096 < ck);
  const std::string limit = std::to_string((other + ck) / 2 / 1024);
  const fs::path a = d / "a";
  const std::string cmd = at("compact:200") + " bash -c \"trap '' XFSZ; ulimit -f " + limit + "; exec " +
                          quote(SOFTSAND_EXE) + " run " + kShort + " --out " + quote(a.string()) + "\" 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  const int status = pclose(pipe.release());
  INFO(out);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 4);
  CHECK(has(out, "checkpoint_interrupted.h5"));
  for (const auto& e : fs::directory_iterator(a)) CHECK_MESSAGE(e.path().filename().string()[0] != '.', e.path());
  CHECK_FALSE(fs::exists(a / "checkpoint_interrupted.h5"));
  const nlohmann::json s = summary(a);
  CHECK(s["status"] == "failed");
  CHECK(has(s.value("message", ""), "checkpoint"));
  fs::remove_all(d);
}

TEST_CASE("restart: SIGINT during setup exits 130 at once, with nothing to continue") {
  const fs::path d = scratch("setup");
  Result r = run("run " + kShort + " --out " + quote((d / "a").string()), at("setup"));
  CHECK(r.code == 130);
  CHECK(has(r.output, "interrupted during setup"));
  CHECK_FALSE(fs::exists(d / "a" / "checkpoint_interrupted.h5"));
  CHECK_FALSE(fs::exists(d / "a" / "stage_compact.csv"));
  fs::remove_all(d);
}

TEST_CASE("run folder: --overwrite replaces only softsand's own files, never an input") {
  const fs::path d = scratch("overwrite");
  // A folder softsand did not make: refused, untouched.
  fs::create_directories(d / "mine" / "sub");
  std::ofstream(d / "mine" / "notes.txt") << "my notes";
  std::ofstream(d / "mine" / "case.yaml") << "name: x";
  Result r = run("run " + kShort + " --out " + quote((d / "mine").string()) + " --overwrite");
  CHECK(r.code == 2);
  CHECK(has(r.output, "not a softsand run folder"));
  CHECK(slurp(d / "mine" / "notes.txt") == "my notes");
  CHECK(fs::exists(d / "mine" / "case.yaml"));
  CHECK(fs::is_directory(d / "mine" / "sub"));

  // A run folder: its own files are replaced, a file added by the user is kept.
  const fs::path a = d / "a";
  REQUIRE(run("run " + kShort + " --out " + quote(a.string()), at("compact:100")).code == 130);
  CHECK(fs::exists(a / softsand::app::kRunFolderMarker));
  std::ofstream(a / "notes.txt") << "kept";
  std::ofstream(a / "stage_old.csv") << "from an earlier run";
  Result again = run("run " + kShort + " --out " + quote(a.string()));
  CHECK(again.code == 2);
  CHECK(has(again.output, "already holds an earlier run"));
  // The restart source inside the folder to be replaced: refused, the checkpoint stays.
  Result src = run("run " + kShort + " --restart " + quote((a / "checkpoint_interrupted.h5").string()) + " --out " +
                   quote(a.string()) + " --overwrite");
  CHECK(src.code == 2);
  CHECK(has(src.output, "input of this run"));
  CHECK(fs::exists(a / "checkpoint_interrupted.h5"));
  Result over = run("run " + kShort + " --out " + quote(a.string()) + " --overwrite", at("compact:50"));
  CHECK(over.code == 130);
  CHECK(slurp(a / "notes.txt") == "kept");
  CHECK_FALSE(fs::exists(a / "stage_old.csv"));
  CHECK(has(slurp(a / "log.txt"), "kept what softsand did not write: notes.txt"));
  CHECK(fs::exists(a / "checkpoint_interrupted.h5"));

  // --until-stage naming no stage: refused before the folder exists.
  Result until = run("run " + kShort + " --until-stage nope --out " + quote((d / "u").string()));
  CHECK(until.code == 2);
  CHECK(has(until.output, "nope"));
  CHECK_FALSE(fs::exists(d / "u"));
  fs::remove_all(d);
}
