#pragma once
// Counter-based random numbers: the value for (seed, stream, counter) is a pure function of
// its arguments, so parallel loops draw the same numbers for any thread count or order.
// The mixing function is SplitMix64's finaliser applied to a combined key (Steele et al.,
// "Fast splittable pseudorandom number generators", OOPSLA 2014).
#include <cmath>
#include <cstdint>
#include <numbers>

namespace softsand {

class CounterRng {
 public:
  explicit CounterRng(std::uint64_t seed, std::uint64_t stream = 0) : key_(mix(seed ^ mix(stream + 0x9E3779B97F4A7C15ull))) {}

  // 64 random bits for a counter value.
  std::uint64_t bits(std::uint64_t counter) const { return mix(key_ + mix(counter)); }

  // Uniform in [0, 1), 53 bits.
  double uniform(std::uint64_t counter) const {
    return static_cast<double>(bits(counter) >> 11) * 0x1.0p-53;
  }

  // Standard normal from two uniforms (Box-Muller); uses counters 2c and 2c+1.
  double normal(std::uint64_t counter) const {
    const double u1 = 1.0 - uniform(2 * counter);  // in (0, 1]
    const double u2 = uniform(2 * counter + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  static std::uint64_t mix(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t key_;
};

}  // namespace softsand
