#pragma once
// Which lattice cells each particle covers, with its own solid fraction there, and the
// cell-major tables the PSM kernel reads (psm_collision.hpp).
//
// Two views of the same (cell, particle) entries:
//  * particle-major (entries of particle i are [p_start[i], p_start[i+1]), in cell order):
//    rebuilt per particle, only for particles whose position changed since they were last
//    mapped (bitwise, or by more than MapOptions::remap_distance), all of them after the DEM
//    reordered or deleted particles;
//  * cell-major (entries of padded cell n are [first[n], first[n] + count[n]), in particle
//    order; the cells in the order the particle-major list first reaches them): a counting
//    sort of the particle-major list, rebuilt when any particle was remapped. The rebuild
//    costs O(entries): it touches only the cells covered now and before, never a sweep of
//    the lattice (the per-cell arrays are reset at the previously covered cells only).
// The kernel's data (B, u_s, force) live in one slot per entry: for a cell with exactly one
// entry the slot is the padded cell index itself (the dense per-cell arrays of PsmDense,
// B < 0 in cells without entries), for cells with two or more entries it is
// padded_cells + the cell-major position (the per-entry tables of Psm; B = -2 in the dense slot).
// Cells that are not fluid in the lattice (walls, inlets, plates) get no entry: the fluid
// there is not simulated. Overlapping (cemented) grains: eps = min(1, sum_s eps_s) and each
// particle keeps the share B_s = B(eps, tau) eps_s / sum_s eps_s for its force.
//
// Forces: each entry's force slot is written by the kernel of its cell; a particle sums its
// own entries in particle-major order (fixed), so the totals are the same bits for any
// thread count. Torque about the centre: sum of r x F with r the cell-centre offset.
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "coupling/psm_collision.hpp"
#include "coupling/solid_fraction.hpp"
#include "dem/particle_store.hpp"
#include "lbm/lattice.hpp"

namespace softsand::coupling {

struct MapOptions {
  Vec3 origin = Vec3::Zero();  // SI position of the lattice corner (cell (0,0,0) starts here)
  double dx = 1;               // m
  int samples = 6;             // sub-grid points per axis in cut cells
  Weighting weighting = Weighting::noble_torczynski;
  // Remap a particle when it moved more than this (cells) since it was last mapped; 0:
  // at any change of its position (exact). A small value (0.05) skips most remaps of slow
  // grains; the cover then lags the particle by at most that distance.
  double remap_distance = 0;
};

class ParticleMap {
 public:
  // Bytes per padded lattice cell of the per-cell tables (B, u_s, force: 7 doubles; first,
  // count; the eps sum), for `softsand check`'s memory figure.
  static constexpr std::size_t bytes_per_padded_cell = 7 * sizeof(double) + 2 * sizeof(std::int32_t) + sizeof(double);

  ParticleMap(const lbm::Lattice& lattice, MapOptions options);

  // Remaps moved particles and rebuilds the cell-major tables if anything changed.
  // tau: the relaxation time for B. Returns the number of particles remapped.
  Index update(const dem::ParticleStore& p, double tau);
  // Forgets the mapped positions: the next update remaps everything.
  void invalidate() { ids_.clear(); }
  // Solid velocity v + omega x r (lattice units) at each entry's cell centre.
  // dt, dx: LBM time step and cell size (SI).
  void set_solid_velocities(const dem::ParticleStore& p, double dt);
  // Hydrodynamic force and torque on each particle (SI) from the last kernel pass;
  // force_scale = rho dx^4 / dt^2 (N per lattice force unit).
  void sum_forces(double force_scale, std::vector<Vec3>& force, std::vector<Vec3>& torque) const;

  PsmTables tables();             // per entry, cells with two or more entries
  PsmDenseTables dense_tables();  // per padded cell, cells with at most one entry
  // Padded indices of the cells with two or more entries, ascending.
  const std::vector<Index>& multi_cells() const { return multi_; }
  const MapOptions& options() const { return opt_; }
  std::size_t entries() const { return p_cell_.size(); }
  // Capped solid fraction of every interior cell, layout x fastest then y then z.
  std::vector<double> cell_solid_fraction() const;
  // Per-particle sum of its own eps (cell units^3): its discretised volume.
  std::vector<double> particle_volumes() const;
  // Positions (SI) at which particles were last mapped (checkpoint), and their restore:
  // the entries are recomputed from them, so a restart reproduces the tables bitwise.
  const std::vector<Vec3>& mapped_positions() const { return x_mapped_; }
  void restore(const dem::ParticleStore& p, const std::vector<Vec3>& mapped, double tau);
  // Sum over entries of the momentum the fluid received from the particles in the last
  // kernel pass (lattice units; minus the sum of the forces).
  std::array<double, 3> fluid_momentum_gain() const;

 private:
  void map_particle(std::size_t i, const Vec3& x, double radius, std::vector<CellCover>& out) const;
  void rebuild_tables(double tau);

  const lbm::Lattice& lat_;
  MapOptions opt_;
  GridShape grid_;
  // particle-major
  std::vector<Index> ids_;          // ids at the last update (order check)
  std::vector<Vec3> x_mapped_;
  std::vector<double> r_mapped_;
  std::vector<std::vector<CellCover>> covers_;  // per particle
  std::vector<std::int32_t> p_start_;
  std::vector<Index> p_cell_;       // padded cell index
  std::vector<double> p_eps_, p_rx_, p_ry_, p_rz_;
  std::vector<std::int32_t> p_pos_;  // cell-major slot of each particle-major entry
  std::vector<Index> p_slot_;        // kernel slot of each particle-major entry
  // cell-major
  std::vector<std::int32_t> first_, count_;  // per padded cell (count 0: no entry)
  std::vector<Index> covered_;       // cells with entries, in first-reached order
  std::vector<std::int32_t> c_particle_;
  std::vector<Index> c_slot_;        // kernel slot of each cell-major entry
  std::vector<Index> multi_;         // cells with two or more entries
  // kernel slots: [0, padded) dense per cell, [padded, padded + entries) per entry
  Index padded_ = 0;
  std::vector<double> s_b_, s_usx_, s_usy_, s_usz_, s_fx_, s_fy_, s_fz_;
  // inputs of the last set_solid_velocities (a particle whose v, omega and dt are the same
  // bits and whose entries were not rebuilt keeps its slots' u_s)
  std::vector<Vec3> v_set_, w_set_;
  double dt_set_ = -1;
  bool velocities_valid_ = false;
  double tau_ = -1;
  std::vector<double> eps_sum_;        // per padded cell, nonzero only at covered_
};

}  // namespace softsand::coupling
