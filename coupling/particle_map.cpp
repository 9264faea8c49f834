#include "coupling/particle_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include <Eigen/Geometry>

#include "core/parallel.hpp"

namespace softsand::coupling {

namespace {
constexpr int max_count = std::numeric_limits<std::uint8_t>::max();  // entries a cell (count_)

[[noreturn]] void too_many_grains_in_a_cell() {
  throw InputError("coupling: more than 255 grains cover one lattice cell: the grains are far smaller than "
                   "the lattice spacing, which the partially saturated cells cannot resolve (use a smaller "
                   "fluid dx, or no fluid for grains this small)");
}

// A remap of more than this share of the particles rebuilds every cell (a counting sort,
// cheaper than sorting the cells of so many covers); both give the same tables.
constexpr std::size_t full_rebuild_divisor = 4;

// The index each particle of `now` had in `before` (both lists of unique ids), if `now` is a
// reordering of `before` (the DEM sorts its particles by cell at every neighbour-list
// rebuild); false otherwise (particles added or lost).
bool old_indices(const std::vector<Index>& before, const std::vector<Index>& now, std::vector<std::int32_t>& old) {
  if (before.size() != now.size()) return false;
  std::vector<std::pair<Index, std::int32_t>> by_id(before.size());
  for (std::size_t i = 0; i < before.size(); ++i) by_id[i] = {before[i], std::int32_t(i)};
  std::sort(by_id.begin(), by_id.end());
  old.resize(now.size());
  for (std::size_t i = 0; i < now.size(); ++i) {
    const auto it = std::lower_bound(by_id.begin(), by_id.end(), std::pair<Index, std::int32_t>{now[i], -1});
    if (it == by_id.end() || it->first != now[i]) return false;
    old[i] = it->second;
  }
  return true;
}

template <class T>
void reorder(std::vector<T>& v, const std::vector<std::int32_t>& old) {
  std::vector<T> out(old.size());
  for (std::size_t i = 0; i < old.size(); ++i) out[i] = std::move(v[std::size_t(old[i])]);
  v.swap(out);
}
}  // namespace

ParticleMap::ParticleMap(const lbm::Lattice& lattice, MapOptions options) : lat_(lattice), opt_(options) {
  if (!(opt_.dx > 0) || !std::isfinite(opt_.dx)) throw InputError("coupling: lattice spacing dx must be > 0");
  if (opt_.samples < 1 || opt_.samples > 32)
    throw InputError("coupling: solid-fraction samples per axis must be in [1, 32]");
  if (!(opt_.remap_distance >= 0) || opt_.remap_distance > 0.5)
    throw InputError("coupling: remap_distance must be in [0, 0.5] cells");
  const auto& s = lattice.size();
  grid_.n = {s.nx, s.ny, s.nz};
  for (int a = 0; a < 3; ++a) grid_.periodic[a] = lattice.periodic(a);
  padded_ = lattice.padded_cells();
  const std::size_t P = std::size_t(padded_);
  if (padded_ > std::numeric_limits<std::int32_t>::max())
    throw InputError("coupling: the lattice has more cells than the coupling's 32-bit tables index");
  count_.assign(P, 0);
  first_.assign(P, 0);
  clear_tables();
}

void ParticleMap::map_particle(const Vec3& x, double radius, std::vector<Entry>& out) const {
  thread_local std::vector<CellCover> cover;
  cover.clear();
  const Vec3 p = (x - opt_.origin) / opt_.dx;
  sphere_cover({p.x(), p.y(), p.z()}, radius / opt_.dx, grid_, opt_.samples, cover);
  out.clear();
  out.reserve(cover.size());  // exact: a vector's doubling would waste up to half
  const double pc[3] = {p.x(), p.y(), p.z()};
  for (const CellCover& c : cover)
    if (lat_.flag(c.ijk[0], c.ijk[1], c.ijk[2]) == lbm::fluid_flag) {
      // The unwrapped cell the cover reached (r = i + 1/2 - p) and its periodic image.
      const double r[3] = {c.rx, c.ry, c.rz};
      std::array<std::int8_t, 3> image{0, 0, 0};
      for (int a = 0; a < 3; ++a) {
        const long unwrapped = std::lround(r[a] + pc[a] - 0.5);
        const long periods = (unwrapped - c.ijk[std::size_t(a)]) / grid_.n[std::size_t(a)];
        // The kernel's slots keep one image a cell in 2 bits an axis (psm_pack_image).
        if (periods < -1 || periods > 1)
          throw InputError("coupling: a grain's cover reaches beyond the next periodic image (the grain is "
                           "larger than the periodic fluid box along axis " + std::string(1, "xyz"[a]) +
                           "): make the box at least a grain diameter wide");
        image[std::size_t(a)] = std::int8_t(periods);
      }
      out.push_back({std::int32_t(lat_.index(c.ijk[0], c.ijk[1], c.ijk[2])), -1, c.eps, image});
    }
}

Index ParticleMap::update(const dem::ParticleStore& p, double tau) {
  const std::size_t n = p.size();
  bool periodic_changed = false;
  for (int a = 0; a < 3; ++a)
    if (grid_.periodic[a] != lat_.periodic(a)) {
      grid_.periodic[a] = lat_.periodic(a);
      periodic_changed = true;
    }
  // Reordered particles (the same set): their covers follow them to their new indices and
  // the tables are relabelled in place. Remapping all of them cost most of heleshaw_paper's
  // solid-fraction time, and rebuilding every table most of the rest (coupling/README.md).
  if (ids_ != p.id && !periodic_changed && entries_.size() == n) {
    std::vector<std::int32_t> old;
    if (old_indices(ids_, p.id, old)) {
      reorder(x_mapped_, old);
      reorder(r_mapped_, old);
      reorder(entries_, old);
      relabel_tables();
      ids_ = p.id;
      partials_.clear();  // they name particles of the old order
    }
  }
  const bool new_particles = ids_ != p.id || periodic_changed || entries_.size() != n;
  if (new_particles) {  // new or deleted particles: map all again
    ids_ = p.id;
    x_mapped_.assign(n, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    r_mapped_.assign(n, 0.0);
    partials_.clear();  // they name particles of the old order
  }
  std::vector<char> moved_flag(n, 0);
  const double remap2 = opt_.remap_distance * opt_.remap_distance * opt_.dx * opt_.dx;
  parallel_for(n, [&](std::size_t i) {
    const bool moved = remap2 > 0 ? !((p.x[i] - x_mapped_[i]).squaredNorm() <= remap2) : !(p.x[i] == x_mapped_[i]);
    moved_flag[i] = moved || p.radius[i] != r_mapped_[i];
  });
  std::vector<std::int32_t> moved;
  for (std::size_t i = 0; i < n; ++i)
    if (moved_flag[i]) moved.push_back(std::int32_t(i));
  if (moved.empty() && !new_particles && tau == tau_) return 0;

  std::vector<std::vector<Entry>> fresh(moved.size());
  parallel_for(
      moved.size(), [&](std::size_t j) { map_particle(p.x[std::size_t(moved[j])], p.radius[std::size_t(moved[j])], fresh[j]); },
      4);
  for (const std::int32_t i : moved) {
    x_mapped_[std::size_t(i)] = p.x[std::size_t(i)];
    r_mapped_[std::size_t(i)] = p.radius[std::size_t(i)];
  }
  if (new_particles || tau != tau_ || moved.size() * full_rebuild_divisor > n) {
    clear_tables();
    entries_.resize(n);
    for (std::size_t j = 0; j < moved.size(); ++j) entries_[std::size_t(moved[j])].swap(fresh[j]);
    build_tables(tau);
    ++full_rebuilds_;
  } else {
    std::vector<Index> old_cells;
    for (std::size_t j = 0; j < moved.size(); ++j) {
      std::vector<Entry>& es = entries_[std::size_t(moved[j])];
      for (const Entry& e : es) old_cells.push_back(e.cell);
      entry_count_ += fresh[j].size();
      entry_count_ -= es.size();
      es.swap(fresh[j]);
    }
    update_cells(moved, std::move(old_cells));
  }
  return Index(moved.size());
}

void ParticleMap::restore(const dem::ParticleStore& p, const std::vector<Vec3>& mapped, double tau) {
  if (mapped.size() != p.size()) throw InputError("coupling checkpoint: mapped positions do not match the particles");
  for (int a = 0; a < 3; ++a) grid_.periodic[a] = lat_.periodic(a);
  clear_tables();
  ids_ = p.id;
  x_mapped_ = mapped;
  r_mapped_ = p.radius;
  entries_.assign(p.size(), {});
  parallel_for(p.size(), [&](std::size_t i) { map_particle(x_mapped_[i], r_mapped_[i], entries_[i]); }, 16);
  build_tables(tau);
}

void ParticleMap::clear_tables() {
  for (const std::vector<Entry>& es : entries_)
    for (const Entry& e : es) count_[std::size_t(e.cell)] = 0;
  // The sentinels of the dense kernel: no entry, three or more entries (psm_collision.hpp).
  block_.assign(2, no_entry);
  free_blocks_.clear();
  s_b_.assign(2, 0.0);
  s_particle_.assign(2, 0);  // the resting particle, set by tables()
  s_image_.assign(2, psm_no_image);
  s_b_[std::size_t(psm_no_entry_slot)] = psm_no_entry_b;
  s_b_[std::size_t(psm_shared_slot)] = psm_shared_b;
  entry_count_ = shared_count_ = 0;
}

void ParticleMap::build_tables(double tau) {
  tau_ = tau;
  const std::size_t n = entries_.size();
  // Counting sort over the covered cells only, the references of a cell in particle order.
  std::vector<Index> cells;
  entry_count_ = 0;
  for (const std::vector<Entry>& es : entries_) {
    entry_count_ += es.size();
    for (const Entry& e : es) {
      std::uint8_t& m = count_[std::size_t(e.cell)];
      if (m == max_count) too_many_grains_in_a_cell();
      if (m++ == 0) cells.push_back(e.cell);
    }
  }
  // Blocks in cell order: the dense kernel gathers the slots of consecutive cells, which
  // then lie close together (in the order the entries reach them they would be scattered).
  std::sort(cells.begin(), cells.end());
  std::int32_t next = std::int32_t(block_.size());  // after the sentinels
  shared_count_ = 0;
  for (const Index c : cells) {
    const std::int32_t m = count_[std::size_t(c)];
    first_[std::size_t(c)] = next;
    next += m;
    if (m > 1) shared_count_ += std::size_t(m);
  }
  block_.resize(std::size_t(next), no_entry);
  resize_slots(std::size_t(next), false);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < entries_[i].size(); ++k) {
      const std::size_t c = std::size_t(entries_[i][k].cell);
      block_[std::size_t(first_[c]++)] = {std::int32_t(i), std::int32_t(k)};  // the cursor; set back below
    }
  for (const Index c : cells) {
    first_[std::size_t(c)] -= count_[std::size_t(c)];
    set_cell(c);
  }
}

void ParticleMap::relabel_tables() {
  // The slots stay where they are; only the particle they name changes. A cell of one entry
  // needs nothing more. A shared cell's block is put back in particle order and its B
  // recomputed (the eps sum is taken in particle order, so it may change in the last bit).
  std::vector<Index> shared;
  for (std::size_t i = 0; i < entries_.size(); ++i)
    for (std::size_t k = 0; k < entries_[i].size(); ++k) {
      const Entry& e = entries_[i][k];
      const std::size_t slot = std::size_t(e.slot);
      block_[slot] = {std::int32_t(i), std::int32_t(k)};
      s_particle_[slot] = std::int32_t(i);
      const std::size_t c = std::size_t(e.cell);
      if (count_[c] > 1 && e.slot == first_[c]) shared.push_back(e.cell);
    }
  for (const Index c : shared) {
    const auto first = block_.begin() + first_[std::size_t(c)];
    std::sort(first, first + count_[std::size_t(c)],
              [](const EntryRef& a, const EntryRef& b) { return a.particle < b.particle; });
    set_cell(c);
  }
}

void ParticleMap::update_cells(const std::vector<std::int32_t>& moved, std::vector<Index> old_cells) {
  // The new entries of the moved particles by cell; within a cell in particle order (the
  // moved list ascends, a particle's entries in cover order).
  struct Added {
    Index cell;
    EntryRef ref;
  };
  std::vector<Added> added;
  std::vector<char> is_moved(entries_.size(), 0);
  for (const std::int32_t i : moved) {
    is_moved[std::size_t(i)] = 1;
    const std::vector<Entry>& es = entries_[std::size_t(i)];
    for (std::size_t k = 0; k < es.size(); ++k) added.push_back({es[k].cell, {i, std::int32_t(k)}});
  }
  std::stable_sort(added.begin(), added.end(), [](const Added& a, const Added& b) { return a.cell < b.cell; });
  std::vector<Index>& cells = old_cells;  // the cells covered before or now, ascending
  for (const Added& a : added) cells.push_back(a.cell);
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());

  const auto before = [](const EntryRef& a, const EntryRef& b) {
    return a.particle < b.particle || (a.particle == b.particle && a.k < b.k);
  };
  std::vector<EntryRef> kept, refs;
  auto a = added.begin();
  for (const Index c : cells) {
    const std::size_t ci = std::size_t(c);
    kept.clear();
    const std::int32_t m_old = count_[ci];
    if (m_old > 0) {
      for (std::int32_t e = 0; e < m_old; ++e) {
        const EntryRef r = block_[std::size_t(first_[ci] + e)];
        if (!is_moved[std::size_t(r.particle)]) kept.push_back(r);
      }
      release_block(first_[ci], m_old);
    }
    refs.clear();
    auto a_end = a;
    while (a_end != added.end() && a_end->cell == c) ++a_end;
    std::size_t u = 0;
    for (; a != a_end; ++a) {
      while (u < kept.size() && before(kept[u], a->ref)) refs.push_back(kept[u++]);
      refs.push_back(a->ref);
    }
    while (u < kept.size()) refs.push_back(kept[u++]);
    if (refs.size() > std::size_t(max_count)) too_many_grains_in_a_cell();
    const std::int32_t m = std::int32_t(refs.size());
    count_[ci] = std::uint8_t(m);
    if (m > 0) {
      first_[ci] = allocate_block(m);
      std::copy(refs.begin(), refs.end(), block_.begin() + first_[ci]);
    }
    set_cell(c);
  }
}

void ParticleMap::set_cell(Index c) {
  const std::size_t ci = std::size_t(c);
  const std::int32_t m = count_[ci];
  if (m == 0) return;  // the dense kernel reads the no-entry sentinel
  const auto ref = [&](std::int32_t e) { return block_[std::size_t(first_[ci] + e)]; };
  double sum = 0;  // in particle order
  for (std::int32_t e = 0; e < m; ++e) sum += entry(ref(e)).eps;
  const double b = psm_weight(std::min(1.0, sum), tau_, opt_.weighting);
  for (std::int32_t e = 0; e < m; ++e) {
    const EntryRef r = ref(e);
    Entry& en = entry(r);
    const Index slot = first_[ci] + e;
    const std::size_t k = std::size_t(slot);
    en.slot = std::int32_t(slot);
    s_b_[k] = b * en.eps / sum;
    s_particle_[k] = r.particle;
    s_image_[k] = psm_pack_image(en.image[0], en.image[1], en.image[2]);
  }
}

std::int32_t ParticleMap::allocate_block(std::int32_t size) {
  if (size > 1) shared_count_ += std::size_t(size);
  if (std::size_t(size) < free_blocks_.size() && !free_blocks_[std::size_t(size)].empty()) {
    const std::int32_t first = free_blocks_[std::size_t(size)].back();
    free_blocks_[std::size_t(size)].pop_back();
    return first;
  }
  if (block_.size() + std::size_t(size) > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw InputError("coupling: more (cell, grain) entries than the coupling's 32-bit tables index");
  const std::int32_t first = std::int32_t(block_.size());
  block_.resize(block_.size() + std::size_t(size), no_entry);
  resize_slots(block_.size(), true);
  return first;
}

void ParticleMap::resize_slots(std::size_t slots, bool growing) {
  // Reserve exactly, or with a quarter to spare when the slots grow one block at a time (a
  // vector's own doubling would waste up to half of arrays this large).
  const std::size_t reserve = growing ? slots + slots / 4 : slots;
  if (slots > s_b_.capacity()) s_b_.reserve(reserve);
  s_b_.resize(slots, 0.0);
  if (slots > s_particle_.capacity()) s_particle_.reserve(reserve);
  s_particle_.resize(slots, 0);
  if (slots > s_image_.capacity()) s_image_.reserve(reserve);
  s_image_.resize(slots, psm_no_image);
  if (slots > block_.capacity()) block_.reserve(growing ? slots + slots / 4 : slots);
}

void ParticleMap::release_block(std::int32_t first, std::int32_t size) {
  if (size > 1) shared_count_ -= std::size_t(size);
  for (std::int32_t e = 0; e < size; ++e) block_[std::size_t(first + e)] = no_entry;
  if (free_blocks_.size() <= std::size_t(size)) free_blocks_.resize(std::size_t(size) + 1);
  free_blocks_[std::size_t(size)].push_back(first);
}

void ParticleMap::set_solid_velocities(const dem::ParticleStore& p, double dt) {
  const double s = dt / opt_.dx;
  const std::size_t n = p.size();
  for (auto* v : {&p_cx_, &p_cy_, &p_cz_, &p_vx_, &p_vy_, &p_vz_, &p_wx_, &p_wy_, &p_wz_})
    v->assign(n + 1, 0.0);  // [n]: at rest
  for (std::size_t i = 0; i < n; ++i) {
    // The centre as map_particle computes it (slot_offset: the cover's r, the same bits).
    const Vec3 c = (x_mapped_[i] - opt_.origin) / opt_.dx;
    p_cx_[i] = c.x();
    p_cy_[i] = c.y();
    p_cz_[i] = c.z();
    const Vec3 v = p.v[i] * s, w = p.omega[i] * dt;
    p_vx_[i] = v.x();
    p_vy_[i] = v.y();
    p_vz_[i] = v.z();
    p_wx_[i] = w.x();
    p_wy_[i] = w.y();
    p_wz_[i] = w.z();
  }
}

void ParticleMap::sum_forces(double force_scale, std::vector<Vec3>& force, std::vector<Vec3>& torque) const {
  const std::size_t n = entries_.size();
  force.assign(n, Vec3::Zero());
  torque.assign(n, Vec3::Zero());
  // Serial, in block order: the rows are few (a block touches the particles of its slab).
  for (const PsmPartials& b : partials_)
    for (std::size_t j = 0; j < b.particle.size(); ++j) {
      const std::size_t i = std::size_t(b.particle[j]);
      const std::array<double, 6>& a = b.sum[j];
      force[i] += Vec3(a[0], a[1], a[2]);
      torque[i] += Vec3(a[3], a[4], a[5]);
    }
  const double torque_scale = force_scale * opt_.dx;
  for (std::size_t i = 0; i < n; ++i) {
    force[i] *= force_scale;
    torque[i] *= torque_scale;
  }
}

PsmTables ParticleMap::view() const {
  const auto& s = lat_.size();
  return {.first = first_.data(),
          .count = count_.data(),
          .b = s_b_.data(),
          .particle = s_particle_.data(),
          .image = s_image_.data(),
          .cx = p_cx_.data(),
          .cy = p_cy_.data(),
          .cz = p_cz_.data(),
          .vx = p_vx_.data(),
          .vy = p_vy_.data(),
          .vz = p_vz_.data(),
          .wx = p_wx_.data(),
          .wy = p_wy_.data(),
          .wz = p_wz_.data(),
          .particles = entries_.size(),
          .cells = {s.nx, s.ny, s.nz}};
}

PsmTables ParticleMap::tables() {
  if (p_vx_.size() != entries_.size() + 1)
    throw std::logic_error("coupling: the particle velocities are not set for the mapped particles");
  // The sentinels belong to the resting particle (u_s = 0).
  s_particle_[std::size_t(psm_no_entry_slot)] = s_particle_[std::size_t(psm_shared_slot)] =
      std::int32_t(entries_.size());
  return view();
}

std::vector<double> ParticleMap::cell_solid_fraction(int k0, int k1) const {
  const auto& s = lat_.size();
  k0 = std::max(k0, 0);
  k1 = std::min(k1, s.nz);
  const std::size_t layer = std::size_t(s.nx) * std::size_t(s.ny);
  std::vector<double> out(std::size_t(std::max(0, k1 - k0)) * layer, 0.0);
  if (out.empty()) return out;
  const Index lo = lat_.index(0, 0, k0), hi = lat_.index(s.nx - 1, s.ny - 1, k1 - 1);
  for (const std::vector<Entry>& es : entries_)  // particle order, as B's sums
    for (const Entry& e : es) {
      if (e.cell < lo || e.cell > hi) continue;
      const auto c = lat_.coords(e.cell);
      out[std::size_t(c[2] - k0) * layer + std::size_t(c[1]) * std::size_t(s.nx) + std::size_t(c[0])] += e.eps;
    }
  for (double& v : out) v = std::min(1.0, v);
  return out;
}

void ParticleMap::cell_solid_fraction(std::size_t begin, std::span<double> out) const {
  if (out.empty()) return;
  const std::size_t layer = std::size_t(lat_.size().nx) * std::size_t(lat_.size().ny);
  const int k0 = int(begin / layer), k1 = int((begin + out.size() + layer - 1) / layer);
  const std::vector<double> eps = cell_solid_fraction(k0, k1);
  if (begin + out.size() > std::size_t(k0) * layer + eps.size())
    throw std::out_of_range("coupling: solid-fraction values beyond the lattice");
  std::copy_n(eps.begin() + std::ptrdiff_t(begin - std::size_t(k0) * layer), out.size(), out.begin());
}

ParticleMap::Coverage ParticleMap::coverage(Index n) const {
  Coverage c;
  for (const std::vector<Entry>& es : entries_)  // particle order, as B's sums
    for (const Entry& e : es)
      if (e.cell == n) {
        ++c.grains;
        c.solid_fraction += e.eps;
      }
  c.solid_fraction = std::min(1.0, c.solid_fraction);
  return c;
}

std::array<double, 3> ParticleMap::fluid_momentum_gain() const {
  std::array<double, 3> g{0, 0, 0};
  for (const PsmPartials& b : partials_)
    for (const std::array<double, 6>& a : b.sum)
      for (int c = 0; c < 3; ++c) g[std::size_t(c)] -= a[std::size_t(c)];
  return g;
}

std::vector<ParticleMap::CellView> ParticleMap::kernel_view() const {
  std::vector<CellView> out;
  const PsmTables t = view();
  for (Index c = 0; c < padded_; ++c) {
    const std::size_t ci = std::size_t(c);
    const std::int32_t m = count_[ci];
    if (m == 0) continue;  // the dense kernel reads the sentinel
    CellView v{c, {}, {}, {}, {}, {}};
    if (m > 1) v.b.push_back(s_b_[std::size_t(psm_shared_slot)]);  // -2: the exact code
    for (std::int32_t e = 0; e < m; ++e) {
      const EntryRef r = block_[std::size_t(first_[ci] + e)];
      const std::int32_t slot = std::int32_t(entry(r).slot);
      const std::array<int, 3> at = lat_.coords(c);
      double off[3], ux, uy, uz;
      slot_offset(t, slot, at[0], at[1], at[2], off);
      solid_velocity(t, slot, off, ux, uy, uz);
      v.particles.push_back(r.particle);
      v.b.push_back(s_b_[std::size_t(slot)]);
      v.usx.push_back(ux);
      v.usy.push_back(uy);
      v.usz.push_back(uz);
    }
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace softsand::coupling
