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
// y = prefactor x^exponent, fitted by least squares on ln y against ln x (positive pairs only),
// with the standard errors of the exponent and of ln(prefactor) and the 95% intervals they
// give (Student's t with points - 2 degrees of freedom; zero width with fewer than 3 points).
struct PowerLaw {
  double prefactor = 0, exponent = 0;
  int points = 0;
  double se_exponent = 0, se_log_prefactor = 0;
  double t95 = 0;                  // two-sided 95% quantile of Student's t, points - 2 dof
  double mean_log_x = 0, sxx = 0;  // of ln x: for the band of the fitted line
  double residual_sd = 0;          // of ln y about the line
  double exponent_lo() const { return exponent - t95 * se_exponent; }
  double exponent_hi() const { return exponent + t95 * se_exponent; }
  double prefactor_lo() const;
  double prefactor_hi() const;
  // The 95% confidence band of the fitted line (the mean of ln y) at x, as y values.
  double band_lo(double x) const;
  double band_hi(double x) const;
};
PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y);
double student_t95(int dof);  // two-sided 95% quantile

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
