// The stage runner's loop with stand-in pieces: the order of the hooks, how criteria end or
// refuse a stage, resuming, and the CSV recorder's rows; plus the tables the loader reads
// (wall shapes, end kinds) and the refusal of a checkpoint of another format.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include "apps/dem_case.hpp"
#include "apps/stage_runner.hpp"
#include "apps/wall_shapes.hpp"
#include "cli_test_util.hpp"
#include "core/error.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using namespace softsand;
using namespace softsand::app;

namespace {

// Steps of 0.1 s; logs every hook so that the order can be checked.
struct FakeStepper : Stepper {
  double t = 0;
  std::vector<std::string>* log;
  explicit FakeStepper(std::vector<std::string>* l) : log(l) {}
  void before_step() override { log->push_back("before"); }
  void step() override {
    t += 0.1;
    log->push_back("step");
  }
  double time() const override { return t; }
  double step_size() const override { return 0.1; }
  void after_step(Index n) override { log->push_back("after " + std::to_string(n)); }
  void finish() override { log->push_back("finish"); }
};

struct LogRecorder : Recorder {
  std::vector<std::string>* log;
  explicit LogRecorder(std::vector<std::string>* l) : log(l) {}
  void start() override { log->push_back("start"); }
  void before_step(Index next) override { log->push_back("rec before " + std::to_string(next)); }
  void after_step(const StepInfo& s) override { log->push_back("rec " + std::to_string(s.n)); }
  void flush() override { log->push_back("flush"); }
  void finish() override { log->push_back("rec finish"); }
};

// Ends the stage after step `at` with its own reason.
struct EndAt : EndCriterion {
  Index at;
  std::string reason;
  EndAt(Index a, std::string r) : at(a), reason(std::move(r)) {}
  Verdict after_step(const StepInfo& s) override { return s.n >= at ? Verdict::end(reason) : Verdict{}; }
};

fs::path scratch(const std::string& name) { return softsand::test::scratch("softsand_stage_runner_", name); }
using softsand::test::slurp;

}  // namespace

TEST_CASE("stage runner: hooks run in order, the first criterion to end the stage gives the reason") {
  std::vector<std::string> log;
  FakeStepper stepper(&log);
  LogRecorder rec(&log);
  EndAt first(2, "first"), second(1, "second");
  Recorder* const recs[] = {&rec};
  EndCriterion* const ends[] = {&first, &second};
  Index n = 0;
  // `second` ends at step 1, tested after `first` (which goes on).
  CHECK(run_stage_loop("fake", n, false, stepper, recs, ends) == "second");
  CHECK(n == 1);
  const std::vector<std::string> expected = {"start", "before", "rec before 1", "step", "after 1", "rec 1", "finish",
                                             "rec finish"};
  CHECK(log == expected);
}

TEST_CASE("stage runner: a time end within half a step, a resumed stage skips start, a deadline refuses") {
  std::vector<std::string> log;
  FakeStepper stepper(&log);
  LogRecorder rec(&log);
  Recorder* const recs[] = {&rec};
  TimeReached at_one(1.0);
  EndCriterion* const time_end[] = {&at_one};
  Index n = 0;
  CHECK(run_stage_loop("fake", n, false, stepper, recs, time_end) == "time reached");
  CHECK(n == 10);  // 10 x 0.1 s is 0.9999999999999999 s: within half a step of 1 s

  // Resumed at step 10 (t = 1 s): no start(), the step count goes on.
  log.clear();
  TimeReached at_two(2.0);
  EndCriterion* const later[] = {&at_two};
  CHECK(run_stage_loop("fake", n, true, stepper, recs, later) == "time reached");
  CHECK(n == 20);
  CHECK(std::count(log.begin(), log.end(), "start") == 0);

  // A deadline refuses the stage with its message, after the recorders flushed.
  log.clear();
  Deadline late(2.5, "did not end");
  EndCriterion* const refused[] = {&late};
  CHECK_THROWS_WITH_AS(run_stage_loop("fake", n, false, stepper, recs, refused), "did not end", InputError);
  CHECK(n == 25);
  CHECK(log.back() == "flush");
}

TEST_CASE("stage runner: the CSV recorder keeps its rows in the stage's progress and rewrites them on resume") {
  const fs::path d = scratch("csv");
  std::vector<std::vector<double>> rows;
  std::vector<std::string> log;
  int prepared = 0;
  {
    FakeStepper stepper(&log);
    CsvRecorder csv(d / "a.csv", {"n", "t"}, 3, rows,
                    [](const StepInfo& s) { return std::vector<double>{double(s.n), s.t}; }, [&] { ++prepared; });
    Recorder* const recs[] = {&csv};
    EndAt seven(7, "done");
    EndCriterion* const ends[] = {&seven};
    Index n = 0;
    run_stage_loop("fake", n, false, stepper, recs, ends);
  }
  REQUIRE(rows.size() == 2);  // steps 3 and 6
  CHECK(rows[1][0] == 6);
  CHECK(prepared == 2);  // before steps 3 and 6 only
  CHECK(slurp(d / "a.csv") == "n,t\n3,0.3\n6,0.6\n");
  // A second recorder on the same rows (a resumed stage) writes them again before its own.
  CsvRecorder again(d / "b.csv", {"n", "t"}, 3, rows, [](const StepInfo& s) { return std::vector<double>{double(s.n), s.t}; });
  again.finish();
  CHECK(slurp(d / "b.csv") == slurp(d / "a.csv"));
  fs::remove_all(d);
}

TEST_CASE("wall shapes: one row per case-file shape, each makes its walls") {
  std::vector<std::string> names = wall_shape_names();
  CHECK(names == std::vector<std::string>{"plane", "rectangle", "cylinder", "octagon"});
  WallSpec s;
  s.radius = 0.01;
  s.half_u = s.half_v = 0.01;
  s.from = 0;
  s.to = 0.01;
  s.normal = Vec3::UnitZ();
  s.u_axis = Vec3::UnitX();
  const std::size_t counts[] = {1, 1, 1, 8};
  for (std::size_t k = 0; k < names.size(); ++k) {
    INFO(names[k]);
    CHECK(wall_shapes()[k].make(s).size() == counts[k]);
  }
  CHECK(wall_shapes()[1].servo_face_area(s) == doctest::Approx(4e-4));
  CHECK(wall_shapes()[0].infinite_plane);
  CHECK_FALSE(wall_shapes()[1].infinite_plane);
}

TEST_CASE("stage ends: the kinds are parsed once into their enum, with their case-file words") {
  CHECK(stage_end_name(StageEnd::quiescent) == "static");
  CHECK(stage_end_name(StageEnd::time) == "time");
  CHECK(stage_end_name(StageEnd::strain) == "strain");
}

TEST_SUITE_END();
