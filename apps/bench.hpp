#pragma once
// `softsand bench dem|lbm`: timed benchmarks against peers run side by side.
#include "apps/cli.hpp"

namespace softsand::app {
int run_bench(const Options& o);
}
