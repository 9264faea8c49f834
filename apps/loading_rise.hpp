#pragma once
// The rising part of a stress-strain curve, kept compactly at every step of a loading: the
// running maximum of the stress, recorded each time it has grown by a relative step. The
// first strain at which the stress reached a level (E50's strain at half the peak) is then
// read off the table without depending on how often the CSV rows are written.
#include <vector>

namespace softsand::app {

class LoadingRise {
 public:
  // Relative growth of the running maximum between two recorded points: the level a strain
  // is asked for is found within this fraction.
  static constexpr double kRelativeStep = 1e-3;

  // One step of the loading. The first call records the initial stress.
  void add(double stress, double strain);

  bool empty() const { return stress_.empty(); }
  double initial_stress() const { return stress_.empty() ? 0.0 : stress_.front(); }
  // The first strain at which the stress reached `level`, interpolated linearly between the
  // recorded points around it; -1 when it never did, or already had at the first step.
  double strain_at(double level) const;

  const std::vector<double>& stresses() const { return stress_; }
  const std::vector<double>& strains() const { return strain_; }
  void assign(std::vector<double> stress, std::vector<double> strain);  // from a checkpoint

 private:
  std::vector<double> stress_, strain_;  // running maxima and the strain where each was reached
};

// E50, the secant modulus of rock mechanics: half the peak stress over the strain at which the
// stress first reached it. It assumes a curve that starts near zero stress (a seated sample):
// -1 when the loading started at or above kE50MaxInitialFraction of the peak, where the secant
// from the origin measures the preload, not the sample (ucs_small loaded straight from the fixed
// plate starts at 50% of its peak and would give 45 MPa against 63 kPa seated).
constexpr double kE50MaxInitialFraction = 0.1;
double secant_modulus_e50(const LoadingRise& rise, double peak_stress);

}  // namespace softsand::app
