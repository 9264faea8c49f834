#pragma once
// Command line of the softsand program: parsing only; the subcommands live elsewhere.
#include <optional>
#include <string>
#include <vector>

namespace softsand::app {

struct Options {
  std::string command;  // run, check, bench, sweep, keys, export, help, version
  std::string case_file;
  std::string out_dir;  // empty: runs/<case name>, first free suffix
  std::string restart;
  std::string until_stage;             // stop after this stage (empty: run all)
  std::vector<std::string> overrides;  // --set path=value
  int threads = 0;                     // 0: all cores
  bool overwrite = false;
  bool resume = false;  // sweep: continue an earlier sweep folder, keeping its finished runs
  bool json = false;
  bool quick = false;
  double particles = 0;  // bench dem --particles N (0: the default 20,000)
  bool fluid_single = false;  // verify --fluid-precision single: the fluid studies in single storage
  std::vector<std::string> positional;  // e.g. bench target
};

// Throws InputError with a usage hint on a malformed command line. Returns the options;
// command "help" with positional[0] naming the topic prints help.
Options parse_command_line(int argc, char** argv);

// The help text of the program or of one subcommand.
std::string help_text(const std::string& topic);

}  // namespace softsand::app
