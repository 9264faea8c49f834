// The statistics of `softsand verify`: the observed order of convergence and the pass
// criteria of a benchmark (see verify.hpp).
#include "apps/verify.hpp"

#include <cmath>

namespace softsand::app::verify {

std::optional<double> observed_order(const std::vector<RunResult>& runs, bool resolution, double floor) {
  std::vector<double> lx, ly;
  for (const auto& r : runs)
    if (r.error > floor && std::isfinite(r.error) && r.h > 0) {
      lx.push_back(std::log(resolution ? 1.0 / r.h : r.h));
      ly.push_back(std::log(r.error));
    }
  if (lx.size() < 2) return std::nullopt;
  const double n = double(lx.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) mx += lx[i] / n, my += ly[i] / n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) sxy += (lx[i] - mx) * (ly[i] - my), sxx += (lx[i] - mx) * (lx[i] - mx);
  if (sxx <= 0) return std::nullopt;
  return sxy / sxx;
}

bool order_ok(const Benchmark& b) {
  if (!b.expected_order) return true;
  return b.observed_order && std::abs(*b.observed_order - *b.expected_order) <= 0.3 * *b.expected_order;
}

bool benchmark_ok(const Benchmark& b) {
  if (!order_ok(b)) return false;
  if (!b.max_error) return true;
  if (b.runs.empty()) return false;
  const double e = b.runs.back().error;
  return std::isfinite(e) && e <= *b.max_error;
}

}  // namespace softsand::app::verify
