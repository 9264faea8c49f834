#pragma once
// Run log and progress. Messages go to the run's log file and to stderr. On a terminal the
// progress is one line redrawn in place; otherwise a plain line every `plain_interval_s`.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

namespace softsand {

class Log {
 public:
  static Log& get();
  void open_file(const std::filesystem::path& path);  // also keeps echoing to stderr
  void close_file();
  void info(const std::string& message);
  void warn(const std::string& message);
  // To the log file only (e.g. an error that main() prints to stderr itself).
  void file_only(const std::string& message);
  void set_quiet(bool q) { quiet_ = q; }

  // Progress of a stage: simulated time t of t_end (t_end <= 0 when unknown), steps done.
  void progress(const std::string& stage, double t, double t_end, long long steps);
  void end_progress();

 private:
  void write(const std::string& line);
  std::FILE* file_ = nullptr;
  bool quiet_ = false;
  bool tty_ = false;
  bool progress_shown_ = false;
  std::chrono::steady_clock::time_point last_progress_{};
  std::chrono::steady_clock::time_point stage_start_{};
  std::string stage_;
  long long stage_start_steps_ = 0;
  double stage_start_time_ = 0;
  double plain_interval_s_ = 30.0;
};

}  // namespace softsand
