#pragma once
// Which lattice cells each particle covers, with its own solid fraction there, and the
// cell-major tables the PSM kernel reads (psm_collision.hpp).
//
// Two views of the same (cell, particle) entries:
//  * particle-major: each particle's entries, in the cell order of its cover; recomputed
//    only for particles whose position changed since they were last mapped (bitwise, or by
//    more than MapOptions::remap_distance), all of them after the DEM reordered or deleted
//    particles;
//  * cell-major: per padded cell its number of entries, and who they are (the one entry of
//    a single-entry cell; a block of back references for cells with two or more, in
//    particle order).
// The update costs what moved: only the cells covered by a remapped particle, before or
// after, are recomputed (their eps sums, B, slots), never the whole table (a full rebuild,
// the same values, is done when most particles were remapped, the particles changed or tau
// changed). Values depend only on the entries, never on where they are stored, so the
// incremental tables, a full rebuild and a restart give the kernel the same bits.
// The kernel's data (B, u_s, force) live in one slot per entry, compact (not one per
// lattice cell): each covered cell owns the block of slots [first, first + count) of its
// entries, in particle order (slots 0 and 1 are the dense kernel's sentinels, psm_collision.hpp).
// Blocks freed by an update are reused by size (deterministic: the update runs serially in
// cell order). Per padded cell only the count and the first slot are kept.
// Cells that are not fluid in the lattice (walls, inlets, plates) get no entry: the fluid
// there is not simulated. Overlapping (cemented) grains: eps = min(1, sum_s eps_s) and each
// particle keeps the share B_s = B(eps, tau) eps_s / sum_s eps_s for its force; the sum is
// taken in particle order.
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
  // Bytes per padded lattice cell (count, first slot), and per (cell, particle) entry (the
  // particle-major entry, its slot's 7 kernel doubles and back reference), for `softsand
  // check`'s memory figure.
  static constexpr std::size_t bytes_per_padded_cell = 2 * sizeof(std::int32_t);
  static constexpr std::size_t bytes_per_entry = 6 * sizeof(double) + 7 * sizeof(double) + 2 * sizeof(std::int32_t);

  ParticleMap(const lbm::Lattice& lattice, MapOptions options);

  // Remaps moved particles and updates the tables of the cells they covered or cover.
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
  const MapOptions& options() const { return opt_; }
  std::size_t entries() const { return entry_count_; }
  // Entries of cells with two or more entries (their per-entry kernel slots).
  std::size_t shared_entries() const { return shared_count_; }
  // Capped solid fraction of every interior cell, layout x fastest then y then z.
  std::vector<double> cell_solid_fraction() const { return cell_solid_fraction(0, lat_.size().nz); }
  // The same over the layers [k0, k1) only (the same bits as those layers of the whole).
  std::vector<double> cell_solid_fraction(int k0, int k1) const;
  // Positions (SI) at which particles were last mapped (checkpoint), and their restore:
  // the entries are recomputed from them, so a restart reproduces the tables bitwise.
  const std::vector<Vec3>& mapped_positions() const { return x_mapped_; }
  void restore(const dem::ParticleStore& p, const std::vector<Vec3>& mapped, double tau);
  // Sum over entries of the momentum the fluid received from the particles in the last
  // kernel pass (lattice units; minus the sum of the forces).
  std::array<double, 3> fluid_momentum_gain() const;

  // What the kernel sees, for tests: per padded cell B (dense slot) and the entries of its
  // cell (B_s, u_s) in particle order; equal tables give the kernel the same bits.
  struct CellView {
    Index cell;
    std::vector<std::int32_t> particles;
    std::vector<double> b, usx, usy, usz;
    bool operator==(const CellView&) const = default;
  };
  std::vector<CellView> kernel_view() const;

 private:
  // One (cell, particle) entry, particle-major.
  struct Entry {
    Index cell;  // padded index
    Index slot;  // kernel slot (see above)
    double eps;
    double rx, ry, rz;  // cell centre - particle centre, cells (unwrapped)
  };
  struct EntryRef {
    std::int32_t particle, k;  // entries_[particle][k]
  };
  static constexpr EntryRef no_entry{-1, -1};

  void map_particle(const Vec3& x, double radius, std::vector<Entry>& out) const;
  void clear_tables();
  void build_tables(double tau);  // every cell from the particle-major entries
  // Recomputes the cells covered by the particles `moved` (ascending) before (`old_cells`)
  // and now.
  void update_cells(const std::vector<std::int32_t>& moved, std::vector<Index> old_cells);
  // Writes B and the slots of one cell from its references (count_, owner_ or its block).
  void set_cell(Index cell);
  std::int32_t allocate_block(std::int32_t size);
  void resize_slots(std::size_t shared, bool growing);
  void release_block(std::int32_t first, std::int32_t size);
  const Entry& entry(EntryRef r) const { return entries_[std::size_t(r.particle)][std::size_t(r.k)]; }
  Entry& entry(EntryRef r) { return entries_[std::size_t(r.particle)][std::size_t(r.k)]; }

  const lbm::Lattice& lat_;
  MapOptions opt_;
  GridShape grid_;
  double tau_ = -1;
  // particle-major
  std::vector<Index> ids_;  // ids at the last update (order check)
  std::vector<Vec3> x_mapped_;
  std::vector<double> r_mapped_;
  std::vector<std::vector<Entry>> entries_;  // per particle, cover order
  std::size_t entry_count_ = 0, shared_count_ = 0;
  // cell-major, per padded cell
  std::vector<std::int32_t> count_;  // entries (0: none)
  std::vector<std::int32_t> first_;  // one or more: the block of slots [first, first + count)
  // per slot: the entry it belongs to (back reference; no_entry for the sentinels and free
  // slots), and the free blocks by size
  std::vector<EntryRef> block_;
  std::vector<std::vector<std::int32_t>> free_blocks_;
  // kernel slots, [0, block_.size())
  Index padded_ = 0;
  std::vector<double> s_b_, s_usx_, s_usy_, s_usz_, s_fx_, s_fy_, s_fz_;
  // inputs of the last set_solid_velocities (a particle whose v, omega and dt are the same
  // bits and whose slots did not change keeps its slots' u_s)
  std::vector<Vec3> v_set_, w_set_;
  std::vector<char> velocity_stale_;  // per particle: its slots changed since
  double dt_set_ = -1;
  bool velocities_valid_ = false;
};

}  // namespace softsand::coupling
