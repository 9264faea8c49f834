#pragma once
// `softsand bench coupled`: a dense fixed packing of about 2,000 spheres at 8 cells per
// diameter (a jittered FCC at solid fraction 0.6, not a random packing: built in
// milliseconds) with pressure-driven flow along x (pressure faces, density difference
// 2e-4). Times the coupled step split into solid-fraction update, LBM (with PSM), force
// summation and DEM, and the pure LBM step (same lattice, no particles, same operator and
// boundaries). Rounds interleave coupled and pure runs; the fastest round of each counts
// (the machine is shared: figures are noisy), the medians are reported beside them.
#include <string>

namespace softsand::coupling {

struct BenchCoupledOptions {
  int particles = 2000;
  double cells_per_diameter = 8;
  double solid_fraction = 0.6;
  int steps = 2;     // timed steps per round
  int rounds = 20;
  bool mobile = false;  // also step the DEM (particles free: remapped when they move)
  double remap_distance = 0;  // cells (CouplingOptions)
};

struct BenchCoupledResult {
  int nx = 0, ny = 0, nz = 0;
  int particles = 0;
  double covered_cells_fraction = 0;  // cells with eps > 0
  double entries_per_particle = 0;
  // seconds per coupled step (fastest round)
  double t_solid_fraction = 0, t_solid_velocity = 0, t_lbm = 0, t_forces = 0, t_dem = 0, t_coupled = 0;
  double t_pure_lbm = 0;             // seconds per pure LBM step
  double t_coupled_median = 0, t_pure_lbm_median = 0;  // the same, median of the rounds
  double coupling_overhead = 0;      // t_coupled / t_pure_lbm - 1
  double mlups_coupled_2t = 0;       // lattice cells per microsecond of a coupled step
  double mlups_pure = 0;
  double t_initial_map = 0;          // first mapping of all particles, s
  int threads = 0;
  std::string text;
};

BenchCoupledResult bench_coupled(const BenchCoupledOptions& opt = {});

}  // namespace softsand::coupling
