// The parallel wrapper and the counter RNG give the same bits for any thread count.
#include "core/parallel.hpp"
#include "core/rng.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");
#include <tbb/global_control.h>

#include <cmath>
#include <vector>

using namespace softsand;

TEST_CASE("deterministic_sum is identical for 1 and 2 threads") {
  auto f = [](std::size_t i) { return std::sin(0.001 * static_cast<double>(i)) * 1e-3 + 1.0 / (1.0 + i); };
  double s1, s2;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    s1 = deterministic_sum<double>(1000003, f);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    s2 = deterministic_sum<double>(1000003, f);
  }
  CHECK(s1 == s2);
}

TEST_CASE("counter RNG: pure function of (seed, stream, counter), roughly uniform and normal") {
  CounterRng a(42, 1), b(42, 1), c(43, 1);
  CHECK(a.bits(5) == b.bits(5));
  CHECK(a.bits(5) != c.bits(5));
  double mean = 0, var = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = a.uniform(i);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    mean += u;
  }
  mean /= n;
  CHECK(mean == doctest::Approx(0.5).epsilon(0.01));
  mean = 0;
  for (int i = 0; i < n; ++i) {
    const double z = a.normal(i);
    mean += z;
    var += z * z;
  }
  mean /= n;
  var = var / n - mean * mean;
  CHECK(std::fabs(mean) < 0.01);
  CHECK(var == doctest::Approx(1.0).epsilon(0.02));
}
