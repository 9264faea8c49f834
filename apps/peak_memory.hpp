#pragma once
// What the process has used, for summary.json: its peak resident memory (`peak_rss_mib`, to
// hold against `softsand check`'s memory estimate) and its CPU time (`cpu_time_s`: on a
// shared machine the CPU seconds of a stage, not its wall time, calibrate check's run time).
#include <sys/resource.h>

namespace softsand::app {

// Peak resident set size of this process so far, MiB (getrusage; ru_maxrss is in KiB on
// Linux).
inline double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

// CPU time (user + system, all threads) of this process so far, s.
inline double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace softsand::app
