#pragma once
// DEM benchmark (wired into `softsand bench dem` by apps/): the dense cohesive packing of
// the issue, timed at a given thread count.
//
// Scene: N spheres of the paper's material and size distribution (Y = 1e7 Pa, nu = 0.15,
// rho = 2650 kg/m^3, mu = 0.7, e = 0.055; truncated normal [0.9, 1.8] mm, mean 1.363 mm,
// sd 0.3 mm) in a periodic cube at packing fraction 0.600. Built by random insertion at
// radii scaled to a solid fraction of 0.28, frictionless radius growth to the true sizes (no
// cohesion; 0.600 is below frictionless jamming, so growth needs no pressure), then relaxation
// with mu = 0.7 and SJKR cohesion Ch = 3e5 Pa, which pulls neighbours into contact. Measured
// for 20,000 spheres: phi = 0.600, z = 4.67 (4.67 without rattlers), Sigma = 0.93 kPa
// (Sigma/3 = 0.31 kPa), built in ~90 s on a loaded 2-core machine. dt = 4e-6 s, skin 0.2 mm.
// Timed: warm-up steps (untimed) then timed steps. The scene can be written as a LIGGGHTS
// data file so that LIGGGHTS runs exactly the same packing (read_data).
#include "core/types.hpp"
#include "dem/dem_system.hpp"

#include <cstdint>
#include <string>

namespace softsand::dem {

struct DemBenchOptions {
  Index particles = 20000;
  Real packing_fraction = 0.600;
  Real cohesion = 3e5;       // Pa
  Real dt = 4e-6;            // s
  Real skin = 2e-4;          // m
  Index growth_steps = 8000;  // radius growth (scene building)
  Index relax_steps = 5000;   // relaxation with cohesion (scene building)
  Index warmup_steps = 1000;
  Index timed_steps = 2000;
  Real growth_friction = 0.0; // friction while growing (0: reaches 0.600 unjammed), then 0.7
  std::uint64_t seed = 1;
  bool verbose = false;      // print the building progress
  // If set and the file exists, the scene is read from this LIGGGHTS data file instead of
  // being built (no contact history, as LIGGGHTS' read_data); if set and missing, the built
  // scene is written there.
  std::string cache_file;
};

struct DemBenchScene {
  DemSystem system;
  Real packing_fraction = 0;   // in the box
  Real coordination = 0;       // mean over all particles
  Real coordination_non_rattlers = 0;
  Real pressure = 0;           // Sigma/3, Pa (repulsive contacts, Eq. (4))
  Real build_seconds = 0;
  std::string describe() const;
};

struct DemBenchResult {
  int threads = 1;
  Index particles = 0;
  Index steps = 0;
  Real seconds = 0;
  Real particle_steps_per_s = 0;      // wall clock
  Real cpu_seconds = 0;               // CPU time of the process during the timed steps
  Real particle_steps_per_cpu_s = 0;  // per CPU-second (less sensitive to a shared machine)
  Real bytes_per_particle = 0;
  Index rebuilds = 0;          // neighbour rebuilds during the timed steps
  // FNV-1a hash of the bytes of x, v, omega, f and torque after the timed steps: equal hashes
  // mean bitwise equal states (to compare thread counts, or a kernel change against main).
  std::uint64_t state_hash = 0;
};

// Builds the scene (a few tens of seconds for 20,000 particles).
DemBenchScene build_dem_bench_scene(const DemBenchOptions& opt = {});
// The scene repeated nx x ny x nz times in a periodic box of nx L x ny L x nz L (a periodic
// packing tiles into a periodic packing with the same local structure: same phi, contacts
// and pressure); the factors are the most even split of round(particles / base size), so
// `bench dem --particles 5e5` is 25 copies of the 20,000-sphere packing (5 x 5 x 1). Ids are
// id + copy x base size; no contact history (as read_data), velocities copied.
DemBenchScene tile_dem_bench_scene(const DemBenchScene& base, Index particles, const DemBenchOptions& opt = {});
// Writes the scene as a LIGGGHTS data file (atom_style granular).
void write_dem_bench_data(const DemBenchScene& scene, const std::string& path);
// Times a copy of the scene at `threads` threads (tbb::task_arena): warm-up, then timed steps.
// The hash of DemBenchResult::state_hash for a system's particles.
std::uint64_t particle_state_hash(const DemSystem& sys);
DemBenchResult run_dem_bench(const DemBenchScene& scene, int threads, const DemBenchOptions& opt = {});

}  // namespace softsand::dem
