#pragma once
// Error categories of softsand. Each maps to one documented process exit code, so that
// scripts can tell bad input from a numerical blow-up from a full disk.
#include <stdexcept>
#include <string>

namespace softsand {

enum class ExitCode : int {
  success = 0,
  invalid_input = 2,  // the case file or command line is wrong
  instability = 3,    // the watchdog stopped a run that was blowing up
  io_failure = 4,     // a file could not be read or written
  interrupted = 130,  // SIGINT/SIGTERM, after a checkpoint was written
};

// Bad input: the message names the file, line, column and key path where known.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical blow-up caught by a watchdog; the message names the particle or cell, the
// step, the likely cause and a remedy.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file could not be opened, written or renamed.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace softsand
