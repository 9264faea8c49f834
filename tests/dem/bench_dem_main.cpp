// Manual driver of the DEM benchmark (not a ctest test; `softsand bench dem` is the real entry).
//   bench_dem_manual [particles] [data_file] [growth_steps] [growth_friction] [warmup] [timed] [threads]
// threads: the thread counts to time, e.g. "1" or "12" (one digit each; default "12").
// A short run (e.g. warmup 0, timed 300, threads 1) is what callgrind profiles.
#include "apps/studies/bench_dem.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  softsand::dem::DemBenchOptions opt;
  if (argc > 1) opt.particles = std::atoll(argv[1]);
  if (argc > 3) opt.growth_steps = std::atoll(argv[3]);
  if (argc > 4) opt.growth_friction = std::atof(argv[4]);
  if (argc > 5) opt.warmup_steps = std::atoll(argv[5]);
  if (argc > 6) opt.timed_steps = std::atoll(argv[6]);
  const std::string threads = argc > 7 ? argv[7] : "12";
  opt.verbose = true;
  if (argc > 2) opt.cache_file = argv[2];
  const auto scene = softsand::dem::build_dem_bench_scene(opt);
  std::printf("scene: %s\n", scene.describe().c_str());
  for (char c : threads) {
    const int t = c - '0';
    if (t < 1 || t > 9) continue;
    const auto r = softsand::dem::run_dem_bench(scene, t, opt);
    std::printf("threads %d: %.4g particle-steps/s wall (%.3f s for %lld steps), %.4g per CPU-s, %.0f bytes/particle, "
                "%lld rebuilds, state hash %016llx\n", t, r.particle_steps_per_s, r.seconds, static_cast<long long>(r.steps),
                r.particle_steps_per_cpu_s, r.bytes_per_particle, static_cast<long long>(r.rebuilds),
                static_cast<unsigned long long>(r.state_hash));
  }
}
