#pragma once
// printf-style formatting of one number for reports and log lines.
#include <cstdio>
#include <string>

namespace softsand::app {

inline std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace softsand::app
