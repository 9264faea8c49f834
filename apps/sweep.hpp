#pragma once
// `softsand sweep`: the paper's strength study, UCS over lateral forces and cohesions.
#include "apps/cli.hpp"

#include <vector>

#include <string>

namespace softsand::app {
int run_sweep(const Options& o, int threads);

// A sweep file: which case, which keys to vary over which values.
struct SweepSpec {
  std::string name, case_file;
  std::string force_key, cohesion_key;
  std::vector<double> forces, cohesions;
  long long shared_stages = 1;
  std::string measure_stage, result_stage;
};
SweepSpec load_sweep(const std::string& file);

// Least-squares fit of log y = log a + b log x over the points with x, y > 0.
struct PowerLaw {
  double prefactor = 0, exponent = 0;
  int points = 0;
};
PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y);
}  // namespace softsand::app
