#include "apps/stage_runner.hpp"

#include "apps/case_words.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/signals.hpp"

#include <algorithm>
#include <cmath>

namespace softsand::app {

std::string run_stage_loop(const std::string& stage, Index& n, bool resuming, Stepper& stepper,
                           std::span<Recorder* const> recorders, std::span<EndCriterion* const> ends) {
  if (!resuming)
    for (Recorder* r : recorders) r->start();
  auto stop_early = [&] {
    for (Recorder* r : recorders) r->flush();
  };
  std::string reason;
  while (reason.empty()) {
    stepper.before_step();
    for (Recorder* r : recorders) r->before_step(n + 1);
    try {
      stepper.step();
      ++n;
      stepper.after_step(n);
    } catch (const InstabilityError&) {
      rethrow_in_case_words();  // the libraries' watchdogs name no case key
    }
    const StepInfo info{n, stepper.time(), stepper.step_size()};
    for (Recorder* r : recorders) r->after_step(info);
    for (EndCriterion* e : ends) {
      const Verdict v = e->after_step(info);
      if (v.kind == Verdict::Kind::fail) {
        stop_early();
        throw InputError(v.text);
      }
      if (v.kind == Verdict::Kind::end) {
        reason = v.text;
        break;
      }
    }
    // Polled once the step is complete (its row recorded, its end tested): the checkpoint
    // then continues with the next step exactly as the uninterrupted run.
    if (reason.empty() && interrupt_after_step(stage, n)) {
      stop_early();
      throw Interrupted{};
    }
  }
  // The stage ended on this step: a signal (or the test trigger) now stops the run before
  // the next stage (runner), the stage being complete.
  interrupt_after_step(stage, n);
  stepper.finish();
  Log::get().end_progress();
  for (Recorder* r : recorders) r->finish();
  return reason;
}

Verdict TimeReached::after_step(const StepInfo& s) {
  return s.t >= t_end_ - 0.5 * s.dt ? Verdict::end("time reached") : Verdict{};
}

Verdict Deadline::after_step(const StepInfo& s) {
  return s.t >= t_end_ - 0.5 * s.dt ? Verdict::fail(message_) : Verdict{};
}

CsvRecorder::CsvRecorder(std::filesystem::path path, std::vector<std::string> columns, Index every,
                         std::vector<std::vector<double>>& rows, Row row, std::function<void()> prepare)
    : csv_(std::move(path), std::move(columns)), every_(every), rows_(rows), row_(std::move(row)),
      prepare_(std::move(prepare)) {
  for (const auto& r : rows_) csv_.add(r);
}

void CsvRecorder::before_step(Index next) {
  if (prepare_ && next % every_ == 0) prepare_();
}

void CsvRecorder::after_step(const StepInfo& s) {
  if (s.n % every_ != 0) return;
  std::vector<double> row = row_(s);
  csv_.add(row);
  rows_.push_back(std::move(row));
  if (csv_.rows() % 50 == 0) csv_.flush();  // a long stage shows its curve as it goes
}

Index steps_per(double interval_s, double dt) {
  return std::max<Index>(1, static_cast<Index>(std::llround(interval_s / dt)));
}

}  // namespace softsand::app
