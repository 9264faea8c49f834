#include "coupling/particle_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include <Eigen/Geometry>

#include "core/parallel.hpp"

namespace softsand::coupling {

namespace {
// A remap of more than this share of the particles rebuilds every cell (a counting sort,
// cheaper than sorting the cells of so many covers); both give the same tables.
constexpr std::size_t full_rebuild_divisor = 4;
// Entries ahead whose force slots sum_forces prefetches (measured: 6.2 -> 4.8 ms a pass over
// 314k entries on one thread; the same for the u_s stores of set_solid_velocities gave nothing).
constexpr std::size_t prefetch_ahead = 8;

// a x b with the rounding written out: each component a single fused a_i b_j - round(a_j b_i)
// (what GCC's contraction made of Eigen's cross in scalar code), so the bits do not change
// when the vectoriser pairs the components differently (it does, depending on the layout
// of the entries).
inline Vec3 cross_fused(const Vec3& a, double bx, double by, double bz) {
  return Vec3(std::fma(a.y(), bz, -(a.z() * by)), std::fma(a.z(), bx, -(a.x() * bz)), std::fma(a.x(), by, -(a.y() * bx)));
}
inline Vec3 cross_fused(double ax, double ay, double az, const Vec3& b) {
  return Vec3(std::fma(ay, b.z(), -(az * b.y())), std::fma(az, b.x(), -(ax * b.z())), std::fma(ax, b.y(), -(ay * b.x())));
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
  for (const CellCover& c : cover)
    if (lat_.flag(c.ijk[0], c.ijk[1], c.ijk[2]) == lbm::fluid_flag)
      out.push_back({lat_.index(c.ijk[0], c.ijk[1], c.ijk[2]), -1, c.eps, c.rx, c.ry, c.rz});
}

Index ParticleMap::update(const dem::ParticleStore& p, double tau) {
  const std::size_t n = p.size();
  bool periodic_changed = false;
  for (int a = 0; a < 3; ++a)
    if (grid_.periodic[a] != lat_.periodic(a)) {
      grid_.periodic[a] = lat_.periodic(a);
      periodic_changed = true;
    }
  const bool new_particles = ids_ != p.id || periodic_changed || entries_.size() != n;
  if (new_particles) {  // new, reordered or deleted particles: map all again
    ids_ = p.id;
    x_mapped_.assign(n, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    r_mapped_.assign(n, 0.0);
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
  // The sentinels of the dense kernel: no entry, two or more entries (psm_collision.hpp).
  block_.assign(2, no_entry);
  free_blocks_.clear();
  for (auto* v : {&s_b_, &s_usx_, &s_usy_, &s_usz_, &s_fx_, &s_fy_, &s_fz_}) v->assign(2, 0.0);
  s_b_[std::size_t(psm_no_entry_slot)] = psm_no_entry_b;
  s_b_[std::size_t(psm_shared_slot)] = psm_shared_b;
  entry_count_ = shared_count_ = 0;
}

void ParticleMap::build_tables(double tau) {
  tau_ = tau;
  const std::size_t n = entries_.size();
  velocity_stale_.assign(n, 1);
  // Counting sort over the covered cells only, the references of a cell in particle order.
  std::vector<Index> cells;
  entry_count_ = 0;
  for (const std::vector<Entry>& es : entries_) {
    entry_count_ += es.size();
    for (const Entry& e : es)
      if (count_[std::size_t(e.cell)]++ == 0) cells.push_back(e.cell);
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
    const std::int32_t m = std::int32_t(refs.size());
    count_[ci] = m;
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
    if (en.slot != slot) {
      en.slot = slot;
      velocity_stale_[std::size_t(r.particle)] = 1;
    }
    s_b_[std::size_t(slot)] = b * en.eps / sum;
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
  for (auto* v : {&s_b_, &s_usx_, &s_usy_, &s_usz_, &s_fx_, &s_fy_, &s_fz_}) {
    if (slots > v->capacity()) v->reserve(growing ? slots + slots / 4 : slots);
    v->resize(slots, 0.0);
  }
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
  const std::size_t n = entries_.size();
  if (!velocities_valid_ || dt != dt_set_ || v_set_.size() != n) {
    velocities_valid_ = false;
    v_set_.assign(n, Vec3::Zero());
    w_set_.assign(n, Vec3::Zero());
  }
  velocity_stale_.resize(n, 1);
  const bool valid = velocities_valid_;
  parallel_for(
      n,
      [&](std::size_t i) {
        // The same inputs give the same bits: a particle whose v and omega did not change
        // (fixed beds) and whose slots stayed keeps what its slots hold.
        if (valid && !velocity_stale_[i] && std::memcmp(p.v[i].data(), v_set_[i].data(), sizeof(Vec3)) == 0 &&
            std::memcmp(p.omega[i].data(), w_set_[i].data(), sizeof(Vec3)) == 0)
          return;
        v_set_[i] = p.v[i];
        w_set_[i] = p.omega[i];
        velocity_stale_[i] = 0;
        const Vec3 v = p.v[i] * s, w = p.omega[i] * dt;
        for (const Entry& e : entries_[i]) {
          const Vec3 u = v + cross_fused(w, e.rx, e.ry, e.rz);
          const std::size_t slot = std::size_t(e.slot);
          s_usx_[slot] = u.x();
          s_usy_[slot] = u.y();
          s_usz_[slot] = u.z();
        }
      },
      16);
  dt_set_ = dt;
  velocities_valid_ = true;
}

void ParticleMap::sum_forces(double force_scale, std::vector<Vec3>& force, std::vector<Vec3>& torque) const {
  const std::size_t n = entries_.size();
  force.assign(n, Vec3::Zero());
  torque.assign(n, Vec3::Zero());
  parallel_for(
      n,
      [&](std::size_t i) {
        Vec3 F = Vec3::Zero(), T = Vec3::Zero();
        const std::vector<Entry>& es = entries_[i];
        for (std::size_t k = 0; k < es.size(); ++k) {
          const Entry& e = es[k];
          if (k + prefetch_ahead < es.size()) {  // the slots are scattered: misses, overlapped
            const std::size_t ahead = std::size_t(es[k + prefetch_ahead].slot);
            __builtin_prefetch(&s_fx_[ahead]);
            __builtin_prefetch(&s_fy_[ahead]);
            __builtin_prefetch(&s_fz_[ahead]);
          }
          const std::size_t slot = std::size_t(e.slot);
          const Vec3 f(s_fx_[slot], s_fy_[slot], s_fz_[slot]);
          F += f;
          T += cross_fused(e.rx, e.ry, e.rz, f);
        }
        force[i] = F * force_scale;
        torque[i] = T * (force_scale * opt_.dx);
      },
      16);
}

PsmTables ParticleMap::tables() {
  return {first_.data(), count_.data(), s_b_.data(),  s_usx_.data(), s_usy_.data(),
          s_usz_.data(), s_fx_.data(),  s_fy_.data(), s_fz_.data()};
}

PsmDenseTables ParticleMap::dense_tables() {
  return {count_.data(), first_.data(), s_b_.data(), s_usx_.data(), s_usy_.data(),
          s_usz_.data(), s_fx_.data(),  s_fy_.data(), s_fz_.data()};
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

std::array<double, 3> ParticleMap::fluid_momentum_gain() const {
  std::array<double, 3> g{0, 0, 0};
  for (const std::vector<Entry>& es : entries_)
    for (const Entry& e : es) {
      const std::size_t k = std::size_t(e.slot);
      g[0] -= s_fx_[k];
      g[1] -= s_fy_[k];
      g[2] -= s_fz_[k];
    }
  return g;
}

std::vector<ParticleMap::CellView> ParticleMap::kernel_view() const {
  std::vector<CellView> out;
  for (Index c = 0; c < padded_; ++c) {
    const std::size_t ci = std::size_t(c);
    const std::int32_t m = count_[ci];
    if (m == 0) continue;  // the dense kernel reads the sentinel
    CellView v{c, {}, {}, {}, {}, {}};
    if (m > 1) v.b.push_back(s_b_[std::size_t(psm_shared_slot)]);  // -2: the exact code
    for (std::int32_t e = 0; e < m; ++e) {
      const EntryRef r = block_[std::size_t(first_[ci] + e)];
      const std::size_t slot = std::size_t(entry(r).slot);
      v.particles.push_back(r.particle);
      v.b.push_back(s_b_[slot]);
      v.usx.push_back(s_usx_[slot]);
      v.usy.push_back(s_usy_[slot]);
      v.usz.push_back(s_usz_[slot]);
    }
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace softsand::coupling
