#include "apps/loading_rise.hpp"

#include <algorithm>
#include <cmath>

namespace softsand::app {

void LoadingRise::add(double stress, double strain) {
  if (!std::isfinite(stress)) return;
  if (stress_.empty()) {
    stress_.push_back(stress), strain_.push_back(strain);
    return;
  }
  // Record only new maxima, spaced by the relative step (and by an absolute step near zero
  // stress, where a relative one would record every step).
  const double last = stress_.back();
  const double step = kRelativeStep * std::max(std::fabs(last), std::fabs(stress_.front()) + 1e-12);
  if (stress > last + step) stress_.push_back(stress), strain_.push_back(strain);
}

double LoadingRise::strain_at(double level) const {
  if (stress_.empty() || stress_.front() >= level) return -1;
  const auto it = std::lower_bound(stress_.begin(), stress_.end(), level);  // running maxima: sorted
  if (it == stress_.end()) return -1;
  const auto k = static_cast<std::size_t>(it - stress_.begin());
  const double s0 = stress_[k - 1], s1 = stress_[k];
  const double a = s1 > s0 ? (level - s0) / (s1 - s0) : 1.0;
  return strain_[k - 1] + a * (strain_[k] - strain_[k - 1]);
}

void LoadingRise::assign(std::vector<double> stress, std::vector<double> strain) {
  stress_ = std::move(stress);
  strain_ = std::move(strain);
  strain_.resize(stress_.size(), 0.0);
}

double secant_modulus_e50(const LoadingRise& rise, double peak_stress) {
  if (!(peak_stress > 0) || rise.empty() || rise.initial_stress() >= kE50MaxInitialFraction * peak_stress) return -1;
  const double eps50 = rise.strain_at(0.5 * peak_stress);
  return eps50 > 0 ? 0.5 * peak_stress / eps50 : -1;
}

}  // namespace softsand::app
