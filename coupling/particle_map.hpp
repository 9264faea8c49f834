#pragma once
// Which lattice cells each particle covers, with its own solid fraction there, and the
// cell-major tables the PSM kernel reads (psm_collision.hpp).
//
// Two views of the same (cell, particle) entries:
//  * particle-major: each particle's entries, in the cell order of its cover; recomputed
//    only for particles whose position changed since they were last mapped (bitwise, or by
//    more than MapOptions::remap_distance), all of them after the DEM added or deleted
//    particles; a reorder of the same particles (the DEM's sort by cell) moves their covers
//    with them and relabels the tables in place (no remap, no rebuild);
//  * cell-major: per padded cell its number of entries, and who they are (the one entry of
//    a single-entry cell; a block of back references for cells with two or more, in
//    particle order).
// The update costs what moved: only the cells covered by a remapped particle, before or
// after, are recomputed (their eps sums, B, slots), never the whole table (a full rebuild,
// the same values, is done when most particles were remapped, the particles changed or tau
// changed). Values depend only on the entries, never on where they are stored, so the
// incremental tables, a full rebuild and a restart give the kernel the same bits.
// The kernel's data (B, the particle and the periodic image of the cell, from which the
// kernel computes the offset r) live in one slot per entry, compact
// (not one per lattice cell): each covered cell owns the block of slots [first, first + count) of its
// entries, in particle order (slots 0 and 1 are the dense kernel's sentinels, psm_collision.hpp).
// Blocks freed by an update are reused by size (deterministic: the update runs serially in
// cell order). Per padded cell only the count (one byte: at most 255 grains a cell) and the
// first slot are kept.
// Cells that are not fluid in the lattice (walls, inlets, plates) get no entry: the fluid
// there is not simulated. Overlapping (cemented) grains: eps = min(1, sum_s eps_s) and each
// particle keeps the share B_s = B(eps, tau) eps_s / sum_s eps_s for its force; the sum is
// taken in particle order.
//
// Velocities and forces are fused into the kernel (psm_collision.hpp): it computes u_s from
// the particle arrays (set_solid_velocities: v dt/dx and omega dt per particle) and sums
// each entry's force and torque r x F (r the cell-centre offset) into the partials of its
// block of runs; sum_forces adds the blocks' rows in block order (fixed), so the totals are
// the same bits for any thread count.
#include <array>
#include <cstdint>
#include <span>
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
  // particle-major entry, its slot's B, particle, image byte and back reference), for
  // `softsand check`'s memory figure.
  static constexpr std::size_t bytes_per_padded_cell = sizeof(std::uint8_t) + sizeof(std::int32_t);
  static constexpr std::size_t bytes_per_entry =
      3 * sizeof(double) + sizeof(double) + 3 * sizeof(std::int32_t) + sizeof(std::uint8_t);

  ParticleMap(const lbm::Lattice& lattice, MapOptions options);

  // Remaps moved particles and updates the tables of the cells they covered or cover.
  // tau: the relaxation time for B. Returns the number of particles remapped.
  Index update(const dem::ParticleStore& p, double tau);
  // Forgets the mapped positions: the next update remaps everything.
  void invalidate() { ids_.clear(); }
  // The particles' velocities and angular velocities in lattice units (v dt/dx, omega dt),
  // and the centres they were mapped at (cells), from which the kernel computes
  // u_s = v + omega x r at each entry's cell centre. dt: LBM time step (SI). Needed before
  // tables() after every update.
  void set_solid_velocities(const dem::ParticleStore& p, double dt);
  // Hydrodynamic force and torque on each particle (SI) from the last kernel pass (the
  // blocks' partials added in block order); force_scale = rho dx^4 / dt^2 (N per lattice
  // force unit).
  void sum_forces(double force_scale, std::vector<Vec3>& force, std::vector<Vec3>& torque) const;

  // What the kernels read (psm_collision.hpp); throws std::logic_error when the particle
  // velocities are not those of the mapped particles (set_solid_velocities not called).
  PsmTables tables();
  // Where the kernel pass leaves its per-block force partials.
  std::vector<PsmPartials>& force_partials() { return partials_; }
  const MapOptions& options() const { return opt_; }
  std::size_t entries() const { return entry_count_; }
  // Updates that rebuilt every cell's table (most particles remapped, new or deleted
  // particles, a new tau) since construction: the costly case of update().
  Index full_rebuilds() const { return full_rebuilds_; }
  // Entries of cells with two or more entries (their per-entry kernel slots).
  std::size_t shared_entries() const { return shared_count_; }
  // Capped solid fraction of every interior cell, layout x fastest then y then z.
  std::vector<double> cell_solid_fraction() const { return cell_solid_fraction(0, lat_.size().nz); }
  // The same over the layers [k0, k1) only (the same bits as those layers of the whole).
  std::vector<double> cell_solid_fraction(int k0, int k1) const;
  // Values [begin, begin + out.size()) of the whole, from the layers they lie in (a
  // checkpoint's slabs: never the whole array in memory).
  void cell_solid_fraction(std::size_t begin, std::span<double> out) const;
  // What covers padded cell n: the grains with an entry there and their capped solid
  // fraction (a scan of all entries: for reports, not for loops).
  struct Coverage {
    int grains = 0;
    double solid_fraction = 0;
  };
  Coverage coverage(Index n) const;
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
  // One (cell, particle) entry, particle-major. The offset of the cell centre from the
  // particle centre is kept nowhere: the kernel computes it from the cell, the image and the
  // mapped centre (slot_offset: the operations of sphere_cover, so the same bits), which
  // saved 24 bytes here and 24 in the slot (56 MiB of heleshaw_paper's tables). image: the
  // periodic shift of the cell the cover reached, in periods per axis (unwrapped = wrapped +
  // image n; 0 on closed axes).
  struct Entry {
    std::int32_t cell;  // padded index
    std::int32_t slot;  // kernel slot (see above)
    double eps;
    std::array<std::int8_t, 3> image;
  };
  static_assert(sizeof(Entry) == 3 * sizeof(double), "bytes_per_entry counts 3 doubles per entry");
  struct EntryRef {
    std::int32_t particle, k;  // entries_[particle][k]
  };
  static constexpr EntryRef no_entry{-1, -1};

  PsmTables view() const;  // tables() without the sentinels' particle set
  void map_particle(const Vec3& x, double radius, std::vector<Entry>& out) const;
  void clear_tables();
  void build_tables(double tau);  // every cell from the particle-major entries
  // Recomputes the cells covered by the particles `moved` (ascending) before (`old_cells`)
  // and now.
  void update_cells(const std::vector<std::int32_t>& moved, std::vector<Index> old_cells);
  // After entries_ were reordered to the particles' new indices: the slots' particle
  // references follow them, and shared cells are put back in particle order.
  void relabel_tables();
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
  Index full_rebuilds_ = 0;
  // cell-major, per padded cell
  std::vector<std::uint8_t> count_;  // entries (0: none)
  std::vector<std::int32_t> first_;  // one or more: the block of slots [first, first + count)
  // per slot: the entry it belongs to (back reference; no_entry for the sentinels and free
  // slots), and the free blocks by size
  std::vector<EntryRef> block_;
  std::vector<std::vector<std::int32_t>> free_blocks_;
  // kernel slots, [0, block_.size())
  Index padded_ = 0;
  std::vector<double> s_b_;
  std::vector<std::int32_t> s_particle_;
  std::vector<std::uint8_t> s_image_;  // psm_pack_image
  // per particle and one at rest (the sentinels'): mapped centre (cells), lattice velocity
  // and angular velocity
  std::vector<double> p_cx_, p_cy_, p_cz_, p_vx_, p_vy_, p_vz_, p_wx_, p_wy_, p_wz_;
  // the last kernel pass's force partials, one per block of runs
  std::vector<PsmPartials> partials_;
};

}  // namespace softsand::coupling
