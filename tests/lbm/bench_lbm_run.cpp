// bench_lbm_run [threads] [n] [steps]: prints the LBM benchmark (see lbm/bench_lbm.hpp).
#include <cstdio>
#include <cstdlib>

#include "apps/studies/bench_lbm.hpp"

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  const int n = argc > 2 ? std::atoi(argv[2]) : 128;
  const int steps = argc > 3 ? std::atoi(argv[3]) : 10;
  std::printf("%s", softsand::lbm::bench_lbm(threads, n, steps).text().c_str());
  return 0;
}
