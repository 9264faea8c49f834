#pragma once
// `softsand sweep` for the paper's fluid-driven fracture study: fracture area and pattern
// against the inlet pressure, one curve per cohesion. One preparation per cohesion
// (compaction, cementation, fixing the pistons), from whose checkpoint every inlet pressure
// continues. With `equal_sigma` the preparation is repeated with a corrected piston force
// until the pack's mean stress Sigma before injection is the target: at one piston force Sigma
// differs between cohesions, and the paper warns that the cohesions then do not compare.
#include "apps/cli.hpp"

#include <optional>
#include <string>
#include <vector>

namespace softsand::app {

struct HeleShawSweepSpec {
  std::string name, case_file;
  std::string cohesion_key, pressure_key;
  std::vector<double> cohesions, pressures;
  long long shared_stages = 3;
  std::string measure_stage, result_stage;
  struct EqualSigma {
    double target = 0;       // Pa
    std::string force_key;   // the piston force of the compaction stage
    double first_force = 0;  // N, the first preparation's force
    double tolerance = 0.05;  // accepted |Sigma / target - 1|
    int max_preparations = 4;
  };
  std::optional<EqualSigma> equal_sigma;
  // UCS [MPa] = k (Ch Phi_c [MPa])^n, the UCS sweep's fit in the paper's form, to label
  // the cohesions by their strength (optional).
  std::optional<double> ucs_k;
  double ucs_n = 3;
};

// True when `file` is a sweep file of the fracture study (it has `inlet_pressure`).
bool is_heleshaw_sweep(const std::string& file);
HeleShawSweepSpec load_heleshaw_sweep(const std::string& file);
int run_heleshaw_sweep(const Options& o, int threads);

// The piston force of the next preparation towards Sigma = target, from the forces tried
// so far and the Sigma each gave (same length, at least one): proportional from one point
// (Sigma grows about linearly with the force at fixed geometry), the secant through the
// last two afterwards; kept within [1/4, 4] times the last force and positive.
double next_equal_sigma_force(const std::vector<double>& forces, const std::vector<double>& sigmas, double target);

}  // namespace softsand::app
