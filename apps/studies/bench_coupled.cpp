#include "apps/studies/bench_coupled.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <vector>
#include <tbb/info.h>

#include "coupling/coupled_system.hpp"
#include "apps/studies/packing.hpp"
#include "lbm/solver.hpp"

namespace softsand::coupling {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

BenchCoupledResult bench_coupled(const BenchCoupledOptions& opt) {
  BenchCoupledResult r;
  r.threads = tbb::info::default_concurrency();
  const int n_cells = int(std::ceil(std::cbrt(opt.particles / 4.0)));
  double box = 0;
  std::vector<Vec3> centres = jittered_fcc(n_cells, opt.cells_per_diameter, opt.solid_fraction, 12345, box);
  const int L = int(std::lround(box));
  // keep exactly `particles` (drop every k-th: deterministic, spread out)
  if (int(centres.size()) > opt.particles) {
    std::vector<Vec3> kept;
    const double stride = double(centres.size()) / double(centres.size() - std::size_t(opt.particles));
    std::size_t next_drop = 0, dropped = 0;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      if (i == next_drop && dropped < centres.size() - std::size_t(opt.particles)) {
        ++dropped;
        next_drop = std::size_t(std::lround(dropped * stride));
        continue;
      }
      kept.push_back(centres[i] * (double(L) / box));
    }
    centres.swap(kept);
  }
  const double dx = 1e-4, nu = 1e-6, rho = 1000, tau = 0.8;
  const lbm::LbmUnits units = lbm::LbmUnits::from_tau(dx, tau, nu, rho);
  lbm::CollisionParams cp;
  cp.kind = lbm::CollisionKind::trt;
  cp.tau = tau;
  auto setup_faces = [](lbm::Lattice& lat) {
    lbm::BoundaryCondition in, out;
    in.name = "inlet";
    in.kind = out.kind = lbm::BoundaryKind::pressure;
    in.rho = 1.0001;
    out.name = "outlet";
    out.rho = 0.9999;
    lat.set_face(lbm::Face::x_min, lat.add_boundary(in));
    lat.set_face(lbm::Face::x_max, lat.add_boundary(out));
    lat.set_equilibrium(1.0, {0, 0, 0});
    lat.finalize();
  };

  dem::Domain dom;
  dom.hi = Vec3::Constant(L * dx);
  dom.periodic = {true, true, true};
  dem::DemSettings ds;
  ds.skin = 0.1 * dx;
  dem::DemSystem dem(dom, dem::MaterialTable{}, ds);
  const double radius = 0.5 * opt.cells_per_diameter * dx;
  for (const Vec3& c : centres) dem.add_particle(-1, 0, c * dx, radius);
  r.particles = int(centres.size());
  CouplingOptions co;
  co.freeze_particles = !opt.mobile;
  co.remap_distance = opt.remap_distance;
  CoupledSystem sys(std::move(dem), {L, L, L}, units, cp, co);
  setup_faces(sys.lattice());
  r.nx = r.ny = r.nz = L;

  lbm::Lattice pure_lat({L, L, L});
  setup_faces(pure_lat);
  lbm::Solver pure(pure_lat, cp);

  auto t0 = Clock::now();
  sys.step();  // first mapping of every particle
  r.t_initial_map = sys.times().solid_fraction + sys.times().solid_velocity;
  (void)t0;
  pure.step();
  const auto eps = sys.solid_fraction();
  r.covered_cells_fraction =
      double(std::count_if(eps.begin(), eps.end(), [](double e) { return e > 0; })) / double(eps.size());
  r.entries_per_particle = double(sys.map().entries()) / r.particles;

  // Many short rounds, coupled and pure interleaved, and the fastest of each: on a shared
  // machine the other tenants slow some rounds down, never speed one up, so the minimum of
  // many short rounds is the figure that repeats (the median is reported beside it).
  double best_c = std::numeric_limits<double>::infinity(), best_p = best_c;
  std::vector<double> rounds_c, rounds_p;
  StepTimes best_parts;
  for (int round = 0; round < opt.rounds; ++round) {
    sys.reset_times();
    t0 = Clock::now();
    for (int s = 0; s < opt.steps; ++s) sys.step();
    const double tc = since(t0) / opt.steps;
    rounds_c.push_back(tc);
    if (tc < best_c) {
      best_c = tc;
      best_parts = sys.times();
    }
    t0 = Clock::now();
    for (int s = 0; s < opt.steps; ++s) pure.step();
    rounds_p.push_back(since(t0) / opt.steps);
    best_p = std::min(best_p, rounds_p.back());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  r.t_coupled_median = median(rounds_c);
  r.t_pure_lbm_median = median(rounds_p);
  sys.check_fluid();
  r.t_solid_fraction = best_parts.solid_fraction / opt.steps;
  r.t_solid_velocity = best_parts.solid_velocity / opt.steps;
  r.t_lbm = best_parts.lbm / opt.steps;
  r.t_forces = best_parts.forces / opt.steps;
  r.t_dem = best_parts.dem / opt.steps;
  r.t_coupled = best_c;
  r.t_pure_lbm = best_p;
  r.coupling_overhead = best_c / best_p - 1;
  const double cells = double(L) * L * L;
  r.mlups_coupled_2t = cells / best_c * 1e-6;
  r.mlups_pure = cells / best_p * 1e-6;
  std::ostringstream t;
  t.precision(4);
  t << "bench coupled: " << r.particles << " spheres (jittered FCC, phi " << opt.solid_fraction << "), "
    << opt.cells_per_diameter << " cells per diameter, lattice " << L << "^3, " << r.threads << " thread(s), "
    << (opt.mobile ? "mobile" : "fixed") << " particles (remap distance " << opt.remap_distance << " dx), TRT tau " << tau << ", pressure-driven along x\n";
  t << "  cells covered " << 100 * r.covered_cells_fraction << "%, " << r.entries_per_particle
    << " (cell, particle) entries per particle, first mapping " << r.t_initial_map << " s\n";
  t << "  per coupled step (ms): solid fraction " << 1e3 * r.t_solid_fraction << ", solid velocities "
    << 1e3 * r.t_solid_velocity << ", LBM+PSM " << 1e3 * r.t_lbm
    << ", forces " << 1e3 * r.t_forces << ", DEM " << 1e3 * r.t_dem << ", total " << 1e3 * r.t_coupled << "\n";
  t << "  pure LBM step " << 1e3 * r.t_pure_lbm << " ms; coupling overhead " << 100 * r.coupling_overhead
    << "% (target < 30%); MLUPS coupled " << r.mlups_coupled_2t << ", pure " << r.mlups_pure
    << " (fastest of " << opt.rounds << " rounds of " << opt.steps << " steps; shared machine, noisy)\n";
  t << "  medians of the rounds: coupled " << 1e3 * r.t_coupled_median << " ms, pure " << 1e3 * r.t_pure_lbm_median
    << " ms\n";
  r.text = t.str();
  return r;
}

}  // namespace softsand::coupling
