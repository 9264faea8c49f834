#pragma once
// A resolved LBM-DEM system: a DemSystem, a D3Q19 lattice and the partially saturated
// cells between them. One coupled step (step()) reads:
//
//   1. solid fractions of the cells of the particles that moved (ParticleMap::update)
//   2. solid velocities v + omega x r at the covered cells
//   3. one LBM step with PSM around the chosen collision operator (psm_collision.hpp)
//   4. hydrodynamic force and torque per particle (fixed-order sums) -> ext_f / ext_torque
//   5. N DEM steps with those forces held (unless the particles are frozen)
//
// Walls: the DEM's walls are never mapped into the lattice. Fluid boundaries are the
// lattice's own flags and faces (set through lattice() before the first step), so a
// fluid-transparent DEM wall (a screen) is seen by grains only; a wall that should also
// stop the fluid needs its lattice boundary (e.g. Hele-Shaw plates as no-slip faces).
//
// Lubrication correction: none (left out). Below one cell of gap the PSM under-predicts
// the squeeze force; the DEM contact law takes over at contact.
#include <array>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "core/checkpoint.hpp"
#include "core/types.hpp"
#include "coupling/particle_map.hpp"
#include "coupling/psm_solid_collision.hpp"
#include "coupling/subcycling.hpp"
#include "dem/dem_system.hpp"
#include "dem/state_io.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/lattice.hpp"
#include "lbm/solver.hpp"
#include "lbm/units.hpp"

namespace softsand::coupling {

struct CouplingOptions {
  Vec3 origin = Vec3::Zero();  // SI position of the lattice corner
  int samples = 6;             // solid-fraction sub-grid per axis (solid_fraction.hpp)
  Weighting weighting = Weighting::noble_torczynski;
  SolidCollision solid_collision = SolidCollision::nonequilibrium_bounce_back;  // psm_solid_collision.hpp
  // Fully covered cells (B = 1) take SolidFullyCovered (their stress decays, so a grain's
  // interior follows the surrounding pressure) instead of solid_collision; false: the
  // published operator in every cell.
  bool relax_fully_covered = true;
  double remap_distance = 0;   // cells; see MapOptions
  int dem_substeps = 0;        // DEM steps per LBM step; 0: choose from the two time steps
  bool freeze_particles = false;  // fixed beds and drag tests: no DEM steps, forces still summed
  lbm::Precision precision = lbm::Precision::double_precision;  // population storage (lattice.hpp)
  std::array<double, 3> body_force{0, 0, 0};  // fluid body force density, N/m^3 (e.g. a
                                              // mean pressure gradient in periodic flow)
};

// Wall time of the parts of step(), accumulated (s): the solid-fraction update (remap of
// moved grains), the solid velocities at the covered cells, the LBM step with PSM, the
// force sums, the DEM sub-steps.
struct StepTimes {
  double solid_fraction = 0, solid_velocity = 0, lbm = 0, forces = 0, dem = 0;
  double total() const { return solid_fraction + solid_velocity + lbm + forces + dem; }
};

class CoupledSystem {
 public:
  // The lattice covers [origin, origin + size dx]; dx and dt come from units. The DEM's
  // time step is set here to dt_lbm / N. Throws InputError for an invalid tau, or when the
  // DEM domain and the lattice disagree on periodic axes.
  CoupledSystem(dem::DemSystem dem, lbm::LatticeSize size, const lbm::LbmUnits& units,
                lbm::CollisionParams collision, CouplingOptions options);
  // The same on a DemSystem owned by the caller (a case's scene, whose walls and stages
  // go on after the fluid stage); it must outlive this object. Its time step is changed
  // to dt_lbm / N as above.
  struct Borrow {};
  CoupledSystem(dem::DemSystem& dem, Borrow, lbm::LatticeSize size, const lbm::LbmUnits& units,
                lbm::CollisionParams collision, CouplingOptions options);

  lbm::Lattice& lattice() { return *lat_; }
  const lbm::Lattice& lattice() const { return *lat_; }
  dem::DemSystem& dem() { return *dem_; }
  const dem::DemSystem& dem() const { return *dem_; }
  const lbm::LbmUnits& units() const { return units_; }
  const SubcyclingReport& subcycling() const { return sub_; }
  const ParticleMap& map() const { return map_; }
  const CouplingOptions& options() const { return opt_; }
  // Grains held still (fluid forces still summed) or free, from the next step on.
  void set_freeze_particles(bool freeze) { opt_.freeze_particles = freeze; }

  // After changing lattice flags or faces during a run (finalizes the lattice again and
  // remaps every particle: entries exist only on fluid cells).
  void geometry_changed() {
    lat_->finalize();
    map_.invalidate();
  }

  void step();
  // steps coupled steps with the LBM watchdog every `check_every` steps and at the end.
  void run(Index steps, Index check_every = 100);
  Index steps_done() const { return steps_; }
  // The LBM watchdog scan now; throws lbm::WatchdogError (cell, step, likely cause), its
  // message followed by what covers and borders the cell (grains, boundaries).
  void check_fluid() const;
  const StepTimes& times() const { return times_; }
  // Particles remapped by the solid-fraction updates of all steps so far (what the
  // solid-fraction time is spent on; the map's full_rebuilds() counts the costly updates).
  Index remapped_total() const { return remapped_; }
  void reset_times() { times_ = {}; }

  // Hydrodynamic force and torque on each particle from the last LBM step (SI, particle
  // index order), as handed to the DEM.
  const std::vector<Vec3>& hydro_force() const { return force_; }
  const std::vector<Vec3>& hydro_torque() const { return torque_; }
  // Momentum the fluid received from the particles in the last step (SI, N): equal and
  // opposite to the sum of hydro_force() up to round-off.
  Vec3 fluid_reaction() const;

  // Fields over interior cells (x fastest): density, velocity (SI, m/s), gauge pressure
  // (Pa) and solid fraction.
  std::vector<double> solid_fraction() const { return map_.cell_solid_fraction(); }
  std::vector<std::array<double, 3>> velocity() const { return velocity(0, lat_->size().nz); }
  std::vector<double> pressure() const { return pressure(0, lat_->size().nz); }
  // The same over the layers [k0, k1) only (a slice for output costs the slice, not the
  // lattice), the same bits as those layers of the whole fields.
  std::vector<double> solid_fraction(int k0, int k1) const { return map_.cell_solid_fraction(k0, k1); }
  std::vector<std::array<double, 3>> velocity(int k0, int k1) const;
  std::vector<double> pressure(int k0, int k1) const;

  // Checkpoint: the complete coupled state as flat named arrays under "coupling.*" and
  // "dem.*". A system built the same way and restored continues bitwise identically.
  void save(Checkpoint& cp) const;
  void restore(const Checkpoint& cp);

  // The report for `softsand check`: both time steps, ratio, resolution, PSM choices.
  std::string report() const;

 private:
  CoupledSystem(std::unique_ptr<dem::DemSystem> owned, dem::DemSystem* borrowed, lbm::LatticeSize size,
                const lbm::LbmUnits& units, lbm::CollisionParams collision, CouplingOptions options);
  void lbm_step();

  std::unique_ptr<dem::DemSystem> owned_;  // null when borrowed
  dem::DemSystem* dem_;
  std::unique_ptr<lbm::Lattice> lat_;
  lbm::LbmUnits units_;
  lbm::CollisionParams collision_;
  CouplingOptions opt_;
  std::unique_ptr<lbm::Solver> solver_;  // parameter checks and the watchdog scan
  ParticleMap map_;
  std::array<double, 3> force_lattice_{0, 0, 0};
  SubcyclingReport sub_;
  std::vector<Vec3> force_, torque_;
  Index steps_ = 0, remapped_ = 0;
  StepTimes times_;
};

// DemState <-> checkpoint entries under a prefix (e.g. "dem."): see dem/state_io.hpp.
using dem::get_dem_state;
using dem::put_dem_state;

}  // namespace softsand::coupling
