#pragma once
// The process's peak resident memory, for summary.json (`peak_rss_mib`), to hold against
// `softsand check`'s memory estimate.
#include <sys/resource.h>

namespace softsand::app {

// Peak resident set size of this process so far, MiB (getrusage; ru_maxrss is in KiB on
// Linux).
inline double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

}  // namespace softsand::app
