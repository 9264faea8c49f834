#pragma once
// The stability and accuracy report of an LBM setup, printed by `softsand check` and at
// the start of a run. Inputs are the unit conversion, the operator, and the largest
// pressure difference and, if the case knows it, the expected largest speed; without it
// the speed is the Bernoulli bound sqrt(2 dp / rho) (an upper bound: viscous and porous
// flows are slower, so this is pessimistic for Mach and cell Reynolds number).
#include <string>
#include <vector>

#include "lbm/collision_table.hpp"
#include "lbm/units.hpp"

namespace softsand::lbm {

struct StabilityInput {
  CollisionKind collision = CollisionKind::trt;
  double max_pressure_difference = 0;  // Pa, largest imposed |p_a - p_b|
  double max_velocity = 0;             // m/s, expected largest speed; 0: Bernoulli bound
  bool pressure_boundaries = false;    // the case has pressure (open) boundaries
  bool extrapolated_velocity = false;  // ... with BoundaryCondition::extrapolate_velocity
};

enum class Severity {
  warning,  // inaccurate: reported, the run goes on
  error,    // known unstable or badly inaccurate: refused unless the case says "warn"
  fatal,    // impossible (tau <= 1/2): always refused
};

// How a report names the operators it suggests. The library's words name the operators
// ("the regularized operator"); a program passes its own (how its input selects them).
using OperatorWords = std::string (*)(const std::vector<CollisionKind>& kinds);
std::string operator_words(const std::vector<CollisionKind>& kinds);

struct StabilityIssue {
  Severity severity;
  std::string problem;  // what is wrong, with the numbers
  std::string advice;   // what to change, before the suggested operators
  std::vector<CollisionKind> operators;  // operators that avoid the issue (may be none)
  std::string advice_tail;               // what else to change, after them

  // advice, then "or use <the operators>", then advice_tail.
  std::string advice_text(OperatorWords words = operator_words) const;
};

struct StabilityReport {
  CollisionKind collision;
  double dx, dt;                // m, s
  double tau, nu_lattice;
  double delta_rho_over_rho;    // from the largest pressure difference
  double velocity;              // expected largest speed, m/s
  double velocity_lattice;
  double mach;                  // velocity_lattice / c_s
  double cell_reynolds;         // velocity dx / nu
  std::vector<StabilityIssue> issues;

  bool has(Severity s) const;
  std::string text(OperatorWords words = operator_words) const;  // a few lines for humans
};

StabilityReport assess_stability(const LbmUnits& units, const StabilityInput& in);

enum class StabilityPolicy { refuse, warn };
// Throws InputError with text() when the report has a fatal issue, or an error issue under
// StabilityPolicy::refuse.
void enforce(const StabilityReport& report, StabilityPolicy policy, OperatorWords words = operator_words);

// Largest cell Reynolds number (u dx / nu) at which each operator stayed bounded in the
// stiff test of tests/lbm (tau = 0.5 + 1e-4, 3-D Taylor-Green flow); used by the report.
double max_cell_reynolds(CollisionKind kind, double tau);

}  // namespace softsand::lbm
