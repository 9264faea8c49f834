#pragma once
// One loop for every stage. A stage is a Stepper (what one complete step is: a DEM step, or
// a coupled LBM-DEM step), Recorders (what the stage writes: CSV rows, VTK snapshots, the
// peak), and EndCriteria (when it ends). DEM and fluid stages differ only in the pieces
// they plug in (apps/dem_stage.cpp, apps/fluid_scene_stage.cpp); the loop owns the order of
// things and the interrupt protocol. apps/README.md says how to add a criterion or recorder.
#include "core/table.hpp"
#include "core/types.hpp"

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace softsand::app {

// Thrown out of a stage when SIGINT/SIGTERM arrived; the runner checkpoints and exits 130.
struct Interrupted {};

// The step just completed: its number in the stage (from 1), the simulated time after it,
// and the step size it was taken with.
struct StepInfo {
  Index n = 0;
  double t = 0;
  double dt = 0;
};

class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual void before_step() {}  // e.g. ramps of servo targets or inlet pressures
  virtual void step() = 0;       // one complete step
  virtual double time() const = 0;
  virtual double step_size() const = 0;  // of the step just taken
  virtual void after_step(Index n) { (void)n; }  // watchdog checks, progress line
  virtual void finish() {}                       // after the last step
};

class Recorder {
 public:
  virtual ~Recorder() = default;
  virtual void start() {}  // a new stage begins (not called when a checkpoint resumes it)
  virtual void before_step(Index next) { (void)next; }  // step `next` is about to be taken
  virtual void after_step(const StepInfo& s) = 0;
  virtual void flush() {}   // the stage stops early (interrupt, refused end): files complete so far
  virtual void finish() {}  // the stage ended: final rows, snapshots and measures
  // The recorder's figures in the stage's summary entry (called by the stage after the loop).
  virtual void summarize(nlohmann::json& entry) const { (void)entry; }
};

// An end criterion's answer after a step: go on, end (with the reason for the summary), or
// fail (the stage cannot end as asked: an input error with this message).
struct Verdict {
  enum class Kind { go_on, end, fail } kind = Kind::go_on;
  std::string text;
  static Verdict end(std::string reason) { return {Kind::end, std::move(reason)}; }
  static Verdict fail(std::string message) { return {Kind::fail, std::move(message)}; }
};

class EndCriterion {
 public:
  virtual ~EndCriterion() = default;
  virtual Verdict after_step(const StepInfo& s) = 0;
};

// Runs the stage's steps until a criterion ends it and returns that reason. n counts the
// stage's steps and is kept by the caller (a checkpoint resumes at it); resuming skips the
// recorders' start(). After every complete step (its rows recorded, its end tested) a
// signal or SOFTSAND_TEST_INTERRUPT_AT=<stage>:<n> throws Interrupted; one in the stage's
// last step leaves the stage complete and is seen by the runner before the next stage.
std::string run_stage_loop(const std::string& stage, Index& n, bool resuming, Stepper& stepper,
                           std::span<Recorder* const> recorders, std::span<EndCriterion* const> ends);

// ---- Pieces shared by DEM and fluid stages ----

// Ends the stage at t_end (within half a step): "time reached".
class TimeReached : public EndCriterion {
 public:
  explicit TimeReached(double t_end) : t_end_(t_end) {}
  Verdict after_step(const StepInfo& s) override;

 private:
  double t_end_;
};

// Refuses a stage still running at t_end (a static or strain stage past its max_time).
class Deadline : public EndCriterion {
 public:
  Deadline(double t_end, std::string message) : t_end_(t_end), message_(std::move(message)) {}
  Verdict after_step(const StepInfo& s) override;

 private:
  double t_end_;
  std::string message_;
};

// A CSV time series: a row every `every` steps, kept in `rows` too (the stage's progress,
// so that a resumed stage rewrites the same file). prepare(), when set, runs before a step
// that will be recorded (e.g. the fluid mass before it, for the storage rate).
class CsvRecorder : public Recorder {
 public:
  using Row = std::function<std::vector<double>(const StepInfo&)>;
  CsvRecorder(std::filesystem::path path, std::vector<std::string> columns, Index every,
              std::vector<std::vector<double>>& rows, Row row, std::function<void()> prepare = {});
  void before_step(Index next) override;
  void after_step(const StepInfo& s) override;
  void flush() override { csv_.flush(); }
  void finish() override { csv_.flush(); }

 private:
  CsvSeries csv_;
  Index every_;
  std::vector<std::vector<double>>& rows_;
  Row row_;
  std::function<void()> prepare_;
};

// Snapshots (VTK): one when the stage starts, every `every` steps (0: none between), one at
// its end.
class SnapshotRecorder : public Recorder {
 public:
  SnapshotRecorder(Index every, std::function<void()> write) : every_(every), write_(std::move(write)) {}
  void start() override { write_(); }
  void after_step(const StepInfo& s) override {
    if (every_ > 0 && s.n % every_ == 0) write_();
  }
  void finish() override { write_(); }

 private:
  Index every_;
  std::function<void()> write_;
};

// Steps between records for a record interval in seconds (at least 1).
Index steps_per(double interval_s, double dt);

}  // namespace softsand::app
