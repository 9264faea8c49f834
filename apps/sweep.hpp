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

// Post-peak behaviour of one stress-strain curve (strain ascending). The peak is the largest
// stress. `drop` is the stress lost `delta` strain after the peak, relative to the peak
// (1 - mean stress over [peak + 0.75 delta, peak + 1.25 delta] / peak; a brittle sample drops
// most of it, a softening one part, a hardening or flat one ~0). `strain_to_half` is the strain
// from the peak to the first point where the running mean (over delta / 4) falls to half the
// peak. Both are -1 when the curve ends before they can be measured.
struct PostPeak {
  double peak = 0, strain_at_peak = 0;
  double drop = -1, strain_to_half = -1;
};
PostPeak post_peak(const std::vector<double>& strain, const std::vector<double>& stress, double delta);
}  // namespace softsand::app
