#include "core/log.hpp"

#include <unistd.h>

namespace softsand {

Log& Log::get() {
  static Log log;
  return log;
}

void Log::open_file(const std::filesystem::path& path) {
  close_file();
  file_ = std::fopen(path.c_str(), "a");
  tty_ = ::isatty(STDERR_FILENO) == 1;
}

void Log::close_file() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

void Log::write(const std::string& line) {
  if (progress_shown_ && tty_) {
    std::fputs("\r\033[K", stderr);
    progress_shown_ = false;
  }
  if (!quiet_) {
    std::fputs(line.c_str(), stderr);
    std::fputc('\n', stderr);
  }
  if (file_) {
    std::fputs(line.c_str(), file_);
    std::fputc('\n', file_);
    std::fflush(file_);
  }
}

void Log::info(const std::string& message) { write(message); }
void Log::file_only(const std::string& message) {
  if (!file_) return;
  std::fputs(message.c_str(), file_);
  std::fputc('\n', file_);
  std::fflush(file_);
}
void Log::warn(const std::string& message) { write("warning: " + message); }

void Log::progress(const std::string& stage, double t, double t_end, long long steps) {
  const auto now = std::chrono::steady_clock::now();
  if (stage != stage_) {
    stage_ = stage;
    stage_start_ = now;
    stage_start_steps_ = steps;
    stage_start_time_ = t;
  }
  const double since = std::chrono::duration<double>(now - last_progress_).count();
  if (since < (tty_ ? 0.5 : plain_interval_s_)) return;
  last_progress_ = now;
  const double wall = std::chrono::duration<double>(now - stage_start_).count();
  const double rate = wall > 0 ? (steps - stage_start_steps_) / wall : 0.0;
  char buf[256];
  if (t_end > 0 && t > stage_start_time_ && wall > 0) {
    const double left = (t_end - t) / ((t - stage_start_time_) / wall);
    std::snprintf(buf, sizeof buf, "[%s] t = %.4g s of %.4g s, %.0f steps/s, about %.0f s left", stage.c_str(), t,
                  t_end, rate, left);
  } else {
    std::snprintf(buf, sizeof buf, "[%s] t = %.4g s, %lld steps, %.0f steps/s", stage.c_str(), t, steps, rate);
  }
  if (tty_ && !quiet_) {
    std::fprintf(stderr, "\r\033[K%s", buf);
    std::fflush(stderr);
    progress_shown_ = true;
  } else {
    write(buf);
  }
}

void Log::end_progress() {
  if (progress_shown_ && tty_) std::fputs("\r\033[K", stderr);
  progress_shown_ = false;
}

}  // namespace softsand
