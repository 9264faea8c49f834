#include "dem/dem_system.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "dem/contact_model.hpp"
#include "dem/contact/hertz_history_x4.hpp"

#include <algorithm>
#include <stdexcept>
#include <cstddef>
#include <atomic>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>
#include <type_traits>

namespace softsand::dem {

namespace {

constexpr std::size_t kBlock = 1024;  // particles per block of the fixed-order reductions

// A zero-initialised 3-vector for deterministic_sum (Eigen's default constructor does not zero).
struct Sum3 {
  Real a = 0, b = 0, c = 0;
  Sum3& operator+=(const Sum3& o) { a += o.a; b += o.b; c += o.c; return *this; }
  Vec3 vec() const { return {a, b, c}; }
};
Sum3 to_sum(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

std::uint64_t pair_key(Index a, Index b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}
std::uint64_t wall_key(Index pid, Index wid) {
  return (static_cast<std::uint64_t>(pid) << 32) | static_cast<std::uint64_t>(wid);
}
std::string vec_str(const Vec3& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

template <class V>
std::size_t cap_bytes(const V& v) {
  return v.capacity() * sizeof(typename V::value_type);
}

}  // namespace

std::size_t PairList::bytes() const {
  return cap_bytes(start) + cap_bytes(j) + cap_bytes(shift) + cap_bytes(shear) + cap_bytes(rec) + cap_bytes(roll) +
         cap_bytes(rev_start) + cap_bytes(rev);
}
std::size_t WallContactList::bytes() const {
  return cap_bytes(wall_start) + cap_bytes(particle) + cap_bytes(shear) + cap_bytes(force) + cap_bytes(torque_p) +
         cap_bytes(torque_w) + cap_bytes(dn) + cap_bytes(p_start) + cap_bytes(p_list);
}

DemSystem::DemSystem(const Domain& domain, const MaterialTable& materials, const DemSettings& settings)
    : domain_(domain), materials_(materials), settings_(settings) {
  domain_.validate();
  check_cohesion_balance(settings_.contact, materials_);
  if (!(settings_.skin > 0)) throw InputError("dem: the neighbour skin must be > 0");
  if (settings_.dt < 0) throw InputError("dem: the time step must be > 0");
  const Vec3 L = domain_.length();
  for (int sz = -1; sz <= 1; ++sz)
    for (int sy = -1; sy <= 1; ++sy)
      for (int sx = -1; sx <= 1; ++sx)
        shifts_[static_cast<std::size_t>((sx + 1) + 3 * (sy + 1) + 9 * (sz + 1))] =
            Vec3(-sx * L.x(), -sy * L.y(), -sz * L.z());
}

// ---------------------------------------------------------------- particles, walls, settings

Index DemSystem::add_particle(Index id, int type, const Vec3& x, Real radius, const Vec3& v, const Vec3& omega) {
  if (type < 0 || static_cast<std::size_t>(type) >= materials_.num_types())
    throw InputError("dem: particle type " + std::to_string(type) + " does not exist (have " +
                     std::to_string(materials_.num_types()) + " material types)");
  if (id < 0) id = next_id_;
  if (id >= (Index{1} << 31)) throw InputError("dem: particle ids must be below 2^31");
  if (!domain_.inside(x))
    throw InputError("dem: particle " + std::to_string(id) + " at " + vec_str(x) + " m is outside the domain " +
                     vec_str(domain_.lo) + " - " + vec_str(domain_.hi));
  if (id < next_id_) {
    // Ids given out of order (e.g. a data file written after spatial sorting): check for a
    // duplicate in the id set (a linear search here made reading 5e5 grains quadratic).
    if (!id_set_valid_) {
      id_set_.clear();
      id_set_.insert(store_.id.begin(), store_.id.end());
      id_set_valid_ = true;
    }
    if (id_set_.contains(id)) throw InputError("dem: duplicate particle id " + std::to_string(id));
  }
  store_.add(id, type, x, radius, materials_.material(static_cast<std::size_t>(type)).density, v, omega);
  if (id_set_valid_) id_set_.insert(id);
  next_id_ = std::max(next_id_, id + 1);
  rebuild_requested_ = true;
  forces_valid_ = false;
  return id;
}

std::vector<Index> DemSystem::delete_particles(const Region& region, bool delete_inside) {
  std::vector<char> keep(store_.size(), 1);
  std::vector<Index> removed;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    if (region.contains(store_.x[i]) == delete_inside) {
      keep[i] = 0;
      removed.push_back(store_.id[i]);
    }
  }
  if (!removed.empty()) {
    collect_history();
    store_.compact(keep);
    id_set_valid_ = false;
    // Lists are stale: rebuild them now (history is keyed by ids and survives).
    bin(store_.x);
    std::vector<Vec3> origins;
    for (const Wall& w : walls_) origins.push_back(w.origin);
    build_lists(store_.x, origins);
    transfer_history();
    for (std::size_t i = 0; i < store_.size(); ++i) store_.x_ref[i] = store_.x[i];
    for (Wall& w : walls_) w.moved.setZero();
    // Forces stay valid: the remaining particles keep this step's forces for the next half
    // kick (a deleted neighbour's push is felt for half a step more), so a deletion does not
    // perturb contacts elsewhere.
  }
  return removed;
}

Index DemSystem::add_wall(Wall w) {
  if (w.material_type < 0 || static_cast<std::size_t>(w.material_type) >= materials_.num_types())
    throw InputError("dem: wall '" + w.name + "' has material type " + std::to_string(w.material_type) +
                     " which does not exist");
  w.id = next_wall_id_++;
  if (w.name.empty()) w.name = "wall" + std::to_string(w.id);
  w.moved.setZero();
  walls_.push_back(w);
  rebuild_requested_ = true;
  forces_valid_ = false;
  return w.id;
}

std::size_t DemSystem::wall_index(Index wall_id) const {
  for (std::size_t k = 0; k < walls_.size(); ++k)
    if (walls_[k].id == wall_id) return k;
  throw InputError("dem: no wall with id " + std::to_string(wall_id));
}
Wall& DemSystem::wall(Index wall_id) { return walls_[wall_index(wall_id)]; }
const Wall& DemSystem::wall(Index wall_id) const { return walls_[wall_index(wall_id)]; }

void DemSystem::remove_wall(Index wall_id) {
  walls_.erase(walls_.begin() + static_cast<std::ptrdiff_t>(wall_index(wall_id)));
  rebuild_requested_ = true;
  forces_valid_ = false;
}

void DemSystem::set_materials(const MaterialTable& m) {
  check_cohesion_balance(settings_.contact, m);
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (static_cast<std::size_t>(store_.type[i]) >= m.num_types())
      throw InputError("dem: new material table lacks type " + std::to_string(store_.type[i]));
  materials_ = m;
  forces_valid_ = false;
}

void DemSystem::set_external_forces(const std::vector<Vec3>& force, const std::vector<Vec3>& torque) {
  if (force.size() != store_.size() || torque.size() != store_.size())
    throw std::logic_error("dem: external forces for " + std::to_string(force.size()) + " / " +
                           std::to_string(torque.size()) + " particles, the system has " + std::to_string(store_.size()));
  store_.ext_f = force;
  store_.ext_torque = torque;
}

void DemSystem::set_time_step(Real dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("dem: the time step must be > 0");
  settings_.dt = dt;
}
void DemSystem::set_gravity(bool on, const Vec3& g) {
  settings_.gravity = on;
  settings_.g = g;
  forces_valid_ = false;
}
void DemSystem::set_skin(Real skin) {
  if (!(skin > 0)) throw InputError("dem: the neighbour skin must be > 0");
  settings_.skin = skin;
  rebuild_requested_ = true;
}

// ---------------------------------------------------------------- neighbour lists

void DemSystem::bin(const std::vector<Vec3>& pos) {
  const std::size_t n = pos.size();
  Real rmax = 0;
  for (std::size_t i = 0; i < n; ++i) rmax = std::max(rmax, store_.radius[i]);
  const Real cutoff = 2 * rmax + settings_.skin;
  Vec3 lo = domain_.lo, ext = domain_.length();
  for (int a = 0; a < 3; ++a) {
    if (domain_.periodic[a] || n == 0) continue;
    Real mn = pos.empty() ? 0 : pos[0][a], mx = mn;
    for (std::size_t i = 0; i < n; ++i) {
      mn = std::min(mn, pos[i][a]);
      mx = std::max(mx, pos[i][a]);
    }
    lo[a] = mn - 1e-9;
    ext[a] = (mx - mn) + 2e-9;
  }
  Real size = cutoff;
  const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    double total = 1;
    for (int a = 0; a < 3; ++a) {
      ncell_[a] = std::max(1, static_cast<int>(std::floor(ext[a] / size)));
      total *= ncell_[a];
    }
    if (total <= max_cells) break;
    size *= 1.25;
  }
  for (int a = 0; a < 3; ++a) {
    if (domain_.periodic[a] && ncell_[a] < 3)
      throw InputError("dem: the periodic length along " + std::string(1, "xyz"[a]) + " (" + std::to_string(ext[a]) +
                       " m) must be at least 3 x (largest diameter + skin) = " + std::to_string(3 * cutoff) + " m");
    cell_size_[a] = ext[a] / ncell_[a];
  }
  grid_lo_ = lo;
  const std::size_t ncells = static_cast<std::size_t>(ncell_[0]) * ncell_[1] * ncell_[2];
  particle_cell_.resize(n);
  parallel_for(n, [&](std::size_t i) {
    int c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>(std::floor((pos[i][a] - grid_lo_[a]) / cell_size_[a])), 0, ncell_[a] - 1);
    particle_cell_[i] = c[0] + ncell_[0] * (c[1] + ncell_[1] * c[2]);
  });
  cell_start_.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[static_cast<std::size_t>(particle_cell_[i]) + 1];
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_list_.resize(n);
  std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    cell_list_[static_cast<std::size_t>(fill[static_cast<std::size_t>(particle_cell_[i])]++)] =
        static_cast<std::int32_t>(i);
}

void DemSystem::build_lists(const std::vector<Vec3>& pos, const std::vector<Vec3>& wall_origins) {
  const std::size_t n = pos.size();
  const Real skin = settings_.skin;
  // Visits candidate partners j > i of particle i within Ri + Rj + skin, in a fixed order.
  auto for_each_partner = [&](std::size_t i, auto&& emit) {
    const int c = particle_cell_[i];
    const int cx = c % ncell_[0], cy = (c / ncell_[0]) % ncell_[1], cz = c / (ncell_[0] * ncell_[1]);
    const Real ri = store_.radius[i];
    for (int dz = -1; dz <= 1; ++dz) {
      int z = cz + dz, sz = 0;
      if (z < 0 || z >= ncell_[2]) {
        if (!domain_.periodic[2]) continue;
        sz = z < 0 ? -1 : 1;
        z -= sz * ncell_[2];
      }
      for (int dy = -1; dy <= 1; ++dy) {
        int y = cy + dy, sy = 0;
        if (y < 0 || y >= ncell_[1]) {
          if (!domain_.periodic[1]) continue;
          sy = y < 0 ? -1 : 1;
          y -= sy * ncell_[1];
        }
        for (int dx = -1; dx <= 1; ++dx) {
          int x = cx + dx, sx = 0;
          if (x < 0 || x >= ncell_[0]) {
            if (!domain_.periodic[0]) continue;
            sx = x < 0 ? -1 : 1;
            x -= sx * ncell_[0];
          }
          const std::size_t cell = static_cast<std::size_t>(x + ncell_[0] * (y + ncell_[1] * z));
          const std::uint8_t code = static_cast<std::uint8_t>((sx + 1) + 3 * (sy + 1) + 9 * (sz + 1));
          const Vec3 s = shifts_[code];
          for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const std::size_t j = static_cast<std::size_t>(cell_list_[static_cast<std::size_t>(k)]);
            if (j <= i) continue;
            const Real cut = ri + store_.radius[j] + skin;
            if ((pos[i] - pos[j] + s).squaredNorm() < cut * cut) emit(j, code);
          }
        }
      }
    }
  };

  PairList& L = pairs_;
  L.start.assign(n + 1, 0);
  parallel_for(n, [&](std::size_t i) {
    std::int32_t cnt = 0;
    for_each_partner(i, [&](std::size_t, std::uint8_t) { ++cnt; });
    L.start[i + 1] = cnt;
  });
  for (std::size_t i = 0; i < n; ++i) L.start[i + 1] += L.start[i];
  const std::size_t np = static_cast<std::size_t>(L.start[n]);
  auto sized = [np](auto& v) {
    if (v.capacity() < np) v.reserve(np + np / 8);
    v.resize(np);
  };
  sized(L.j);
  sized(L.shift);
  sized(L.shear);
  sized(L.rec);
  if (settings_.contact.rolling != 0)
    L.roll.assign(np, Vec3::Zero());
  else
    L.roll.clear();
  parallel_for(n, [&](std::size_t i) {
    std::size_t p = static_cast<std::size_t>(L.start[i]);
    for_each_partner(i, [&](std::size_t j, std::uint8_t code) {
      L.j[p] = static_cast<std::int32_t>(j);
      L.shift[p] = code;
      L.shear[p].setZero();
      L.rec[p] = {Vec3::Zero(), Vec3::Zero(), 0.0};
      ++p;
    });
  });
  // Reverse lists (counting sort by partner; stable, so each particle's entries are in pair order).
  L.rev_start.assign(n + 1, 0);
  for (std::size_t p = 0; p < np; ++p) ++L.rev_start[static_cast<std::size_t>(L.j[p]) + 1];
  for (std::size_t i = 0; i < n; ++i) L.rev_start[i + 1] += L.rev_start[i];
  sized(L.rev);
  {
    std::vector<std::int32_t> fill(L.rev_start.begin(), L.rev_start.end() - 1);
    for (std::size_t p = 0; p < np; ++p)
      L.rev[static_cast<std::size_t>(fill[static_cast<std::size_t>(L.j[p])]++)] = static_cast<std::int32_t>(p);
  }

  // Wall candidates, wall-major.
  WallContactList& W = wcl_;
  W.wall_start.assign(walls_.size() + 1, 0);
  W.particle.clear();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall probe = walls_[w];
    probe.origin = wall_origins[w];
    for (std::size_t i = 0; i < n; ++i)
      if (probe.closest(pos[i]).dist < store_.radius[i] + skin) W.particle.push_back(static_cast<std::int32_t>(i));
    W.wall_start[w + 1] = static_cast<std::int32_t>(W.particle.size());
  }
  const std::size_t nw = W.particle.size();
  W.shear.assign(nw, Vec3::Zero());
  W.force.assign(nw, Vec3::Zero());
  W.torque_p.assign(nw, Vec3::Zero());
  W.torque_w.assign(nw, Vec3::Zero());
  W.dn.assign(nw, 0.0);
  W.p_start.assign(n + 1, 0);
  for (std::size_t e = 0; e < nw; ++e) ++W.p_start[static_cast<std::size_t>(W.particle[e]) + 1];
  for (std::size_t i = 0; i < n; ++i) W.p_start[i + 1] += W.p_start[i];
  W.p_list.resize(nw);
  {
    std::vector<std::int32_t> fill(W.p_start.begin(), W.p_start.end() - 1);
    for (std::size_t e = 0; e < nw; ++e)
      W.p_list[static_cast<std::size_t>(fill[static_cast<std::size_t>(W.particle[e])]++)] = static_cast<std::int32_t>(e);
  }
}

void DemSystem::collect_history() {
  hist_pp_.clear();
  hist_pw_.clear();
  if (pairs_.start.size() == store_.size() + 1) {
    for (std::size_t i = 0; i < store_.size(); ++i) {
      for (std::int32_t p = pairs_.start[i]; p < pairs_.start[i + 1]; ++p) {
        const std::size_t q = static_cast<std::size_t>(p);
        if (pairs_.rec[q].dn <= 0 && pairs_.shear[q].squaredNorm() == 0) continue;
        const Index a = store_.id[i], b = store_.id[static_cast<std::size_t>(pairs_.j[q])];
        HistEntry h{pair_key(a, b), a < b ? pairs_.shear[q] : Vec3(-pairs_.shear[q])};
        hist_pp_.push_back(h);
      }
    }
  }
  for (std::size_t w = 0; w + 1 < wcl_.wall_start.size() && w < walls_.size(); ++w) {
    for (std::int32_t e = wcl_.wall_start[w]; e < wcl_.wall_start[w + 1]; ++e) {
      const std::size_t q = static_cast<std::size_t>(e);
      if (wcl_.dn[q] <= 0 && wcl_.shear[q].squaredNorm() == 0) continue;
      if (static_cast<std::size_t>(wcl_.particle[q]) >= store_.size()) continue;
      hist_pw_.push_back({wall_key(store_.id[static_cast<std::size_t>(wcl_.particle[q])], walls_[w].id), wcl_.shear[q]});
    }
  }
  auto by_key = [](const HistEntry& a, const HistEntry& b) { return a.key < b.key; };
  std::sort(hist_pp_.begin(), hist_pp_.end(), by_key);
  std::sort(hist_pw_.begin(), hist_pw_.end(), by_key);
}

void DemSystem::transfer_history() {
  auto find = [](const std::vector<HistEntry>& h, std::uint64_t key) -> const HistEntry* {
    auto it = std::lower_bound(h.begin(), h.end(), key, [](const HistEntry& e, std::uint64_t k) { return e.key < k; });
    return (it != h.end() && it->key == key) ? &*it : nullptr;
  };
  if (!hist_pp_.empty()) {
    parallel_for(store_.size(), [&](std::size_t i) {
      const Index a = store_.id[i];
      for (std::int32_t p = pairs_.start[i]; p < pairs_.start[i + 1]; ++p) {
        const std::size_t q = static_cast<std::size_t>(p);
        const Index b = store_.id[static_cast<std::size_t>(pairs_.j[q])];
        if (const HistEntry* h = find(hist_pp_, pair_key(a, b))) {
          pairs_.shear[q] = a < b ? h->shear : Vec3(-h->shear);
          pairs_.rec[q].dn = -1;  // "has history": the pair pass clears it if not touching
        }
      }
    });
  }
  if (!hist_pw_.empty()) {
    for (std::size_t w = 0; w < walls_.size(); ++w)
      for (std::int32_t e = wcl_.wall_start[w]; e < wcl_.wall_start[w + 1]; ++e) {
        const std::size_t q = static_cast<std::size_t>(e);
        if (const HistEntry* h = find(hist_pw_, wall_key(store_.id[static_cast<std::size_t>(wcl_.particle[q])], walls_[w].id)))
          wcl_.shear[q] = h->shear;
      }
  }
  hist_pp_.clear();
  hist_pw_.clear();
}

void DemSystem::rebuild() {
  collect_history();
  const std::size_t n = store_.size();
  const Vec3 L = domain_.length();
  std::vector<char> keep;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3& x = store_.x[i];
    if (!x.allFinite())
      throw WatchdogError("dem: step " + std::to_string(step_) + ": particle " + std::to_string(store_.id[i]) +
                          " has a non-finite position. Likely cause: the time step is too large for the "
                          "contact stiffness and damping. Remedy: reduce dt below the stability limit "
                          "(recommend_time_step() gives it).");
    for (int a = 0; a < 3; ++a) {
      if (domain_.periodic[a]) {
        if (x[a] < domain_.lo[a] || x[a] >= domain_.hi[a]) {
          x[a] -= L[a] * std::floor((x[a] - domain_.lo[a]) / L[a]);
          if (x[a] >= domain_.hi[a]) x[a] = domain_.lo[a];
        }
      } else if (x[a] < domain_.lo[a] || x[a] > domain_.hi[a]) {
        if (keep.empty()) keep.assign(n, 1);
        if (keep[i]) lost_.push_back({store_.id[i], x, step_});
        keep[i] = 0;
      }
    }
  }
  if (!keep.empty()) {
    store_.compact(keep);
    id_set_valid_ = false;
  }
  // Sort particles by cell (spatial locality), then bin again and build.
  bin(store_.x);
  store_.permute(cell_list_);
  bin(store_.x);
  std::vector<Vec3> origins;
  origins.reserve(walls_.size());
  for (const Wall& w : walls_) origins.push_back(w.origin);
  build_lists(store_.x, origins);
  transfer_history();
  for (std::size_t i = 0; i < store_.size(); ++i) store_.x_ref[i] = store_.x[i];
  for (Wall& w : walls_) w.moved.setZero();
  rebuild_requested_ = false;
  ++rebuilds_;
}

bool DemSystem::needs_rebuild() const {
  if (rebuild_requested_) return true;
  const Real half = 0.5 * settings_.skin;
  if (max_disp2_ > half * half) return true;
  for (const Wall& w : walls_)
    if (w.moved.squaredNorm() > half * half) return true;
  return false;
}

// ---------------------------------------------------------------- forces

template <bool Cohesion, bool OneType>
void DemSystem::pair_pass_x4(bool update_history) {
  using x4::V4;
  const std::size_t n = store_.size();
  const std::size_t nt = materials_.num_types();
  const PairCoeffs* tab = materials_.pp_table().data();
  const Real dt = settings_.dt;
  const Vec3* X = store_.x.data();
  const Vec3* V = store_.v.data();
  const Vec3* Wm = store_.omega.data();
  const Real* R = store_.radius.data();
  const Real* M = store_.mass.data();
  const std::int32_t* T = store_.type.data();
  PairList& L = pairs_;
  const std::int32_t* start = L.start.data();
  const std::int32_t* J = L.j.data();
  const std::uint8_t* S = L.shift.data();
  Vec3* shear = L.shear.data();
  PairList::Rec* rec = L.rec.data();
  const Vec3* shifts = shifts_.data();
  const Real ovr = settings_.max_overlap_ratio;
  std::atomic<bool>* alarm = &overlap_alarm_.raised;
  Vec3* Fsum = store_.f.data();
  Vec3* Tsum = store_.torque.data();
  auto coeffs_of = [](const PairCoeffs* c[4]) {
    x4::Coeffs k;
    k.four_thirds_y_eff = V4{c[0]->four_thirds_y_eff, c[1]->four_thirds_y_eff, c[2]->four_thirds_y_eff, c[3]->four_thirds_y_eff};
    k.two_y_eff = V4{c[0]->two_y_eff, c[1]->two_y_eff, c[2]->two_y_eff, c[3]->two_y_eff};
    k.eight_g_eff = V4{c[0]->eight_g_eff, c[1]->eight_g_eff, c[2]->eight_g_eff, c[3]->eight_g_eff};
    k.damp = V4{c[0]->damp, c[1]->damp, c[2]->damp, c[3]->damp};
    k.sqrt_st_over_sn = V4{c[0]->sqrt_st_over_sn, c[1]->sqrt_st_over_sn, c[2]->sqrt_st_over_sn, c[3]->sqrt_st_over_sn};
    k.friction = V4{c[0]->friction, c[1]->friction, c[2]->friction, c[3]->friction};
    k.cohesion = V4{c[0]->cohesion, c[1]->cohesion, c[2]->cohesion, c[3]->cohesion};
    return k;
  };
  x4::Coeffs one{};
  if constexpr (OneType) {
    const PairCoeffs* c[4] = {tab, tab, tab, tab};
    one = coeffs_of(c);
  }
  parallel_for_chunks(n, [=](std::size_t b, std::size_t e) {
    // Thread-local scratch for this chunk's touching pairs: their inputs (Stage, 20 values in
    // five groups of four, one record per pair), turned into lanes by 4 x 4 transposes in
    // registers, and the results turned back the same way.
    struct alignas(32) Stage { Real v[20]; };
    thread_local std::vector<Stage> stage;
    thread_local std::vector<std::size_t> pair_of, owner_of;
    const std::size_t cap = (static_cast<std::size_t>(start[e] - start[b]) + 4) & ~std::size_t{3};
    if (stage.size() < cap) {
      stage.resize(cap);
      pair_of.resize(cap);
      owner_of.resize(cap);
    }
    Stage* st = stage.data();
    // 1. The candidate filter, per owner in pair order: a non-touching pair is cleared, a
    //    touching one is staged.
    std::size_t m = 0;
    for (std::size_t i = b; i < e; ++i) {
      Fsum[i] = Vec3::Zero();
      Tsum[i] = Vec3::Zero();
      const Vec3 xi = X[i], vi = V[i], wi = Wm[i];
      const Real ri = R[i], mi = M[i];
      const std::size_t pend = static_cast<std::size_t>(start[i + 1]);
      for (std::size_t p = static_cast<std::size_t>(start[i]); p < pend; ++p) {
        const std::size_t j = static_cast<std::size_t>(J[p]);
        const Vec3 d = xi - X[j] + shifts[S[p]];
        const Real rj = R[j];
        const Real radsum = ri + rj;
        const Real r2 = d.squaredNorm();
        if (r2 >= radsum * radsum) {
          if (rec[p].dn != 0) {  // contact just ended (or history handed over): clear it
            rec[p] = {Vec3::Zero(), Vec3::Zero(), 0.0};
            shear[p].setZero();
          }
          continue;
        }
        const Vec3 vr = vi - V[j];
        const Vec3& wj = Wm[j];
        const Vec3& sh = shear[p];
        Real* v = st[m].v;
        v[0] = d.x(); v[1] = d.y(); v[2] = d.z(); v[3] = r2;
        v[4] = ri; v[5] = rj; v[6] = mi; v[7] = M[j];
        v[8] = vr.x(); v[9] = vr.y(); v[10] = vr.z(); v[11] = wi.x();
        v[12] = wi.y(); v[13] = wi.z(); v[14] = wj.x(); v[15] = wj.y();
        v[16] = wj.z(); v[17] = sh.x(); v[18] = sh.y(); v[19] = sh.z();
        pair_of[m] = p;
        owner_of[m] = i;
        ++m;
      }
    }
    if (m == 0) return;
    // Spare lanes of the last group repeat the last contact (computed, never stored).
    const std::size_t m4 = (m + 3) & ~std::size_t{3};
    for (std::size_t k = m; k < m4; ++k) st[k] = st[m - 1];
    // 2. Four contacts at a time.
    static_assert(sizeof(PairList::Rec) == 64 && offsetof(PairList::Rec, tor) == 24 && offsetof(PairList::Rec, dn) == 48,
                  "the lanes store a record as two 4-double registers");
    const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);  // the first three doubles (a Vec3)
    std::size_t owner = owner_of[0];
    __m256d Facc = _mm256_setzero_pd(), Tacc = _mm256_setzero_pd();
    for (std::size_t k = 0; k < m4; k += 4) {
      __m256d g[5][4];
      for (std::size_t q = 0; q < 5; ++q) {
        for (std::size_t l = 0; l < 4; ++l) g[q][l] = _mm256_load_pd(st[k + l].v + 4 * q);
        x4::transpose(g[q][0], g[q][1], g[q][2], g[q][3]);
      }
      x4::Contacts c;
      c.d0 = V4(g[0][0]); c.d1 = V4(g[0][1]); c.d2 = V4(g[0][2]); c.r2 = V4(g[0][3]);
      c.ri = V4(g[1][0]); c.rj = V4(g[1][1]); c.mi = V4(g[1][2]); c.mj = V4(g[1][3]);
      c.vr0 = V4(g[2][0]); c.vr1 = V4(g[2][1]); c.vr2 = V4(g[2][2]); c.wi0 = V4(g[2][3]);
      c.wi1 = V4(g[3][0]); c.wi2 = V4(g[3][1]); c.wj0 = V4(g[3][2]); c.wj1 = V4(g[3][3]);
      c.wj2 = V4(g[4][0]); c.s0 = V4(g[4][1]); c.s1 = V4(g[4][2]); c.s2 = V4(g[4][3]);
      x4::Coeffs co;
      if constexpr (OneType) {
        co = one;
      } else {
        const PairCoeffs* cp[4];
        for (std::size_t l = 0; l < 4; ++l) {
          const std::size_t q = std::min(k + l, m - 1);
          cp[l] = tab + static_cast<std::size_t>(T[owner_of[q]]) * nt +
                  static_cast<std::size_t>(T[static_cast<std::size_t>(J[pair_of[q]])]);
        }
        co = coeffs_of(cp);
      }
      const x4::Results o = x4::hertz_history<Cohesion>(c, co, dt, update_history);
      // Alarm: any stored lane beyond the overlap limit (spare lanes repeat a stored contact).
      if (_mm256_movemask_pd(__m256d(o.dn > ovr * x4::vmin(c.ri, c.rj)))) alarm->store(true, std::memory_order_relaxed);
      // Back to one register per contact: [f0 f1 f2 t0], [t1 t2 dn cri], [s0 s1 s2 0]; the
      // first two are the record as it lies in memory (cri lands in its padding).
      __m256d h[3][4] = {{__m256d(o.f0), __m256d(o.f1), __m256d(o.f2), __m256d(o.t0)},
                         {__m256d(o.t1), __m256d(o.t2), __m256d(o.dn), __m256d(o.cri)},
                         {__m256d(o.s0), __m256d(o.s1), __m256d(o.s2), _mm256_setzero_pd()}};
      for (std::size_t q = 0; q < 3; ++q) x4::transpose(h[q][0], h[q][1], h[q][2], h[q][3]);
      const std::size_t cnt = std::min<std::size_t>(4, m - k);
      for (std::size_t l = 0; l < cnt; ++l) {
        const std::size_t p = pair_of[k + l];
        Real* r = reinterpret_cast<Real*>(rec + p);
        _mm256_store_pd(r, h[0][l]);
        _mm256_store_pd(r + 4, h[1][l]);
        _mm256_maskstore_pd(shear[p].data(), xyz, h[2][l]);
        // 3. The owner's sums in pair order, as pair_pass(): F += f, T -= cri (en x Ft).
        if (owner_of[k + l] != owner) {
          _mm256_maskstore_pd(Fsum[owner].data(), xyz, Facc);
          _mm256_maskstore_pd(Tsum[owner].data(), xyz, Tacc);
          owner = owner_of[k + l];
          Facc = Tacc = _mm256_setzero_pd();
        }
        Facc = _mm256_add_pd(Facc, h[0][l]);
        const __m256d tor = _mm256_permute4x64_pd(_mm256_blend_pd(h[0][l], h[1][l], 0b0011), 0x93);  // [t0 t1 t2 .]
        Tacc = _mm256_fnmadd_pd(_mm256_permute4x64_pd(h[1][l], 0xFF), tor, Tacc);
      }
    }
    _mm256_maskstore_pd(Fsum[owner].data(), xyz, Facc);
    _mm256_maskstore_pd(Tsum[owner].data(), xyz, Tacc);
  });
}

template <class Law>
void DemSystem::pair_pass(bool update_history) {
  using Coh = typename Law::Cohesion;
  using Roll = typename Law::Rolling;
  // The default law (hertz, history, none or sjkr, no rolling) runs four contacts at a time.
  if constexpr (x4::kAvailable && std::is_same_v<typename Law::Normal, HertzNormal> &&
                std::is_same_v<typename Law::Tangential, HistoryTangential> && !Roll::enabled) {
    if (materials_.num_types() == 1)
      pair_pass_x4<Coh::enabled, true>(update_history);
    else
      pair_pass_x4<Coh::enabled, false>(update_history);
    return;
  }
  const std::size_t n = store_.size();
  const std::size_t nt = materials_.num_types();
  const PairCoeffs* tab = materials_.pp_table().data();
  const Real dt = settings_.dt;
  const Vec3* X = store_.x.data();
  const Vec3* V = store_.v.data();
  const Vec3* Wm = store_.omega.data();
  const Real* R = store_.radius.data();
  const Real* M = store_.mass.data();
  const std::int32_t* T = store_.type.data();
  PairList& L = pairs_;
  const std::int32_t* start = L.start.data();
  const std::int32_t* J = L.j.data();
  const std::uint8_t* S = L.shift.data();
  Vec3* shear = L.shear.data();
  PairList::Rec* rec = L.rec.data();
  Vec3* roll = L.roll.data();
  const Vec3* shifts = shifts_.data();
  // Runaway overlaps raise an alarm every step (a boolean, so the results stay independent
  // of scheduling); the full watchdog then names the particle.
  const Real ovr = settings_.max_overlap_ratio;
  std::atomic<bool>* alarm = &overlap_alarm_.raised;
  // Capture by value: the loop then keeps the array pointers in registers.
  // The owner's sums over its pairs are taken here (F_i += f, T_i -= cri tor, in pair order,
  // touching pairs only: a non-touching record is +0 and adding it would change no bit) and
  // left in f and torque; gather() continues them with the reverse pairs, in the order it
  // summed every record before. (The last bits differ from that version all the same: with
  // -march=native gcc fuses multiply-adds (FMA) per context, and the context changed.)
  Vec3* Fsum = store_.f.data();
  Vec3* Tsum = store_.torque.data();
  parallel_for_chunks(n, [=](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Vec3 xi = X[i], vi = V[i], wi = Wm[i];
      const Real ri = R[i], mi = M[i];
      const PairCoeffs* row = tab + static_cast<std::size_t>(T[i]) * nt;
      Vec3 F = Vec3::Zero(), Tq = Vec3::Zero();
      for (std::int32_t pp = start[i]; pp < start[i + 1]; ++pp) {
        const std::size_t p = static_cast<std::size_t>(pp);
        const std::size_t j = static_cast<std::size_t>(J[p]);
        const Vec3 d = xi - X[j] + shifts[S[p]];
        const Real rj = R[j];
        const Real radsum = ri + rj;
        const Real r2 = d.squaredNorm();
        if (r2 >= radsum * radsum) {
          if (rec[p].dn != 0) {  // contact just ended (or history handed over): clear it
            rec[p] = {Vec3::Zero(), Vec3::Zero(), 0.0};
            shear[p].setZero();
            if constexpr (Roll::enabled) roll[p].setZero();
          }
          continue;
        }
        const Real r = std::sqrt(r2);
        const Real mj = M[j];
        const Real msum = mi + mj;
        // One division for 1/r, 1/(Ri+Rj) and 1/(mi+mj).
        const Real q = 1.0 / (r * radsum * msum);
        const Real rinv = q * radsum * msum;
        const Vec3 en = d * rinv;
        const Real deltan = radsum - r;
        const Real cri = ri - 0.5 * deltan, crj = rj - 0.5 * deltan;
        const Vec3 vr = vi - V[j];
        const Real vn = vr.dot(en);
        const Vec3 wr = cri * wi + crj * Wm[j];
        ContactKinematics k;
        k.en = en;
        k.deltan = deltan;
        k.reff = ri * rj * (q * r * msum);
        k.meff = mi * mj * (q * r * radsum);
        k.vn = vn;
        k.vtr = (vr - vn * en) - wr.cross(en);
        const PairCoeffs& c = row[static_cast<std::size_t>(T[j])];
        const ContactForce cf =
            contact_force<typename Law::Normal, typename Law::Tangential>(c, k, shear[p], dt, update_history);
        Real fn = cf.fn;
        if constexpr (Coh::enabled) fn += Coh::pair(c.cohesion, r, rinv, ri, rj);
        const Vec3 f = fn * en + cf.ft, tor = en.cross(cf.ft);
        rec[p] = {f, tor, deltan};
        F += f;
        Tq -= cri * tor;
        if constexpr (Roll::enabled) roll[p] = Roll::torque(c, en, k.reff, cf.fn, wi - Wm[j]);
        if (deltan > ovr * std::min(ri, rj)) alarm->store(true, std::memory_order_relaxed);
      }
      Fsum[i] = F;
      Tsum[i] = Tq;
    }
  });
}

template <class Law>
void DemSystem::wall_pass(bool update_history) {
  using Coh = typename Law::Cohesion;
  using Roll = typename Law::Rolling;
  const std::size_t nt = materials_.num_types();
  const PairCoeffs* tab = materials_.pw_table().data();
  const Real dt = settings_.dt;
  WallContactList& W = wcl_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    const std::size_t b0 = static_cast<std::size_t>(W.wall_start[w]);
    const std::size_t cnt = static_cast<std::size_t>(W.wall_start[w + 1]) - b0;
    parallel_for(cnt, [&](std::size_t k) {
      const std::size_t e = b0 + k;
      const std::size_t i = static_cast<std::size_t>(W.particle[e]);
      const Vec3 xi = store_.x[i];
      const Real ri = store_.radius[i];
      const WallGeom g = wall.closest(xi);
      const Real deltan = ri - g.dist;
      if (deltan <= 0) {
        W.dn[e] = 0;
        W.shear[e].setZero();
        return;
      }
      const Vec3 en = g.en;
      const Vec3 vr = store_.v[i] - wall.velocity;
      const Real vn = vr.dot(en);
      const Real cr = ri - 0.5 * deltan;
      ContactKinematics kin;
      kin.en = en;
      kin.deltan = deltan;
      kin.reff = ri;
      kin.meff = store_.mass[i];
      kin.vn = vn;
      kin.vtr = (vr - vn * en) - (cr * store_.omega[i]).cross(en);
      const PairCoeffs& c = tab[static_cast<std::size_t>(store_.type[i]) * nt + static_cast<std::size_t>(wall.material_type)];
      const ContactForce cf =
          contact_force<typename Law::Normal, typename Law::Tangential>(c, kin, W.shear[e], dt, update_history);
      Real fn = cf.fn;
      if constexpr (Coh::enabled) fn += Coh::wall(c.cohesion, g.dist, ri);
      const Vec3 F = fn * en + cf.ft;
      W.force[e] = F;
      W.torque_p[e] = -cr * en.cross(cf.ft);
      W.torque_w[e] = (g.q - wall.origin).cross(-F);
      if constexpr (Roll::enabled) {  // the wall takes the reaction of the rolling torque
        const Vec3 tr = Roll::torque(c, en, ri, cf.fn, store_.omega[i]);
        W.torque_p[e] += tr;
        W.torque_w[e] -= tr;
      }
      W.dn[e] = deltan;
      if (deltan > settings_.max_overlap_ratio * ri) overlap_alarm_.raised.store(true, std::memory_order_relaxed);
    });
    const Sum3 fs = deterministic_sum<Sum3>(cnt, [&](std::size_t k) {
      const std::size_t e = b0 + k;
      return W.dn[e] > 0 ? to_sum(W.force[e]) : Sum3{};
    });
    const Sum3 ts = deterministic_sum<Sum3>(cnt, [&](std::size_t k) {
      const std::size_t e = b0 + k;
      return W.dn[e] > 0 ? to_sum(W.torque_w[e]) : Sum3{};
    });
    walls_[w].force = -fs.vec();
    walls_[w].torque = ts.vec();
    if (wall.motion == WallMotion::servo) {
      // How the load answers the wall's motion (the servo's gain limit, wall.hpp).
      const Sum3 resp = deterministic_sum<Sum3>(cnt, [&](std::size_t k) {
        const std::size_t e = b0 + k;
        const Real dn = W.dn[e];
        if (!(dn > 0)) return Sum3{};
        const std::size_t i = static_cast<std::size_t>(W.particle[e]);
        const Real ri = store_.radius[i];
        const PairCoeffs& c = tab[static_cast<std::size_t>(store_.type[i]) * nt + static_cast<std::size_t>(wall.material_type)];
        Real kn = Law::Normal::stiffness(c, ri, dn);
        if constexpr (Coh::enabled) kn += Coh::wall_stiffness(c.cohesion, ri, dn);
        return Sum3{kn, std::abs(Law::Normal::springs(c, ri, store_.mass[i], dn).gn), 0.0};
      });
      walls_[w].contact_stiffness = resp.a;
      walls_[w].contact_damping = resp.b;
    }
  }
}

template <bool Walls, bool Rolling>
void DemSystem::gather(bool kick) {
  const Real hdt = 0.5 * settings_.dt;
  const std::size_t n = store_.size();
  const PairList& L = pairs_;
  const WallContactList& W = wcl_;
  const bool grav = settings_.gravity;
  const Vec3 g = settings_.g;
  const bool ext = !store_.ext_f.empty();
  ParticleStore& P = store_;
  parallel_for_chunks(n, [=, &P, &L, &W](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      // The owned pairs' sums, left here by the pair pass.
      Vec3 F = P.f[i], Tq = P.torque[i];
      const PairList::Rec* rec = L.rec.data();
      const Real ri = P.radius[i];
      for (std::int32_t k = L.rev_start[i]; k < L.rev_start[i + 1]; ++k) {
        const PairList::Rec& o = rec[static_cast<std::size_t>(L.rev[static_cast<std::size_t>(k)])];
        F -= o.f;
        Tq -= (ri - 0.5 * o.dn) * o.tor;
      }
      if constexpr (Rolling) {  // after the contact torques, in the same pair orders
        for (std::int32_t pp = L.start[i]; pp < L.start[i + 1]; ++pp) Tq += L.roll[static_cast<std::size_t>(pp)];
        for (std::int32_t k = L.rev_start[i]; k < L.rev_start[i + 1]; ++k)
          Tq -= L.roll[static_cast<std::size_t>(L.rev[static_cast<std::size_t>(k)])];
      }
      if constexpr (Walls) {
        for (std::int32_t k = W.p_start[i]; k < W.p_start[i + 1]; ++k) {
          const std::size_t q = static_cast<std::size_t>(W.p_list[static_cast<std::size_t>(k)]);
          if (W.dn[q] > 0) {
            F += W.force[q];
            Tq += W.torque_p[q];
          }
        }
      }
      if (grav) F += P.mass[i] * g;
      if (ext) {
        F += P.ext_f[i];
        Tq += P.ext_torque[i];
      }
      P.f[i] = F;
      P.torque[i] = Tq;
      if (kick) {  // second half kick of velocity Verlet, fused into this pass
        P.v[i] += (hdt / P.mass[i]) * F;
        P.omega[i] += (hdt / P.inertia[i]) * Tq;
      }
    }
  });
}

void DemSystem::compute_forces(bool update_history, bool kick) {
  // The law is dispatched once per pass to the kernel templated on its slots.
  const ContactLaw& law = settings_.contact;
  visit_contact_law(law, materials_.any_pp_cohesion(), [&]<class K>(std::type_identity<K>) { pair_pass<K>(update_history); });
  const bool rolling = law.rolling != 0;
  if (walls_.empty()) {
    if (rolling) gather<false, true>(kick); else gather<false, false>(kick);
  } else {
    visit_contact_law(law, materials_.any_pw_cohesion(), [&]<class K>(std::type_identity<K>) { wall_pass<K>(update_history); });
    if (rolling) gather<true, true>(kick); else gather<true, false>(kick);
  }
  forces_valid_ = true;
}

// ---------------------------------------------------------------- integration

void DemSystem::integrate_first() {
  const std::size_t n = store_.size();
  const Real dt = settings_.dt, hdt = 0.5 * dt;
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  block_max_.assign(nb, 0.0);
  parallel_for(
      nb,
      [&](std::size_t blk) {
        Real mx = 0;
        const std::size_t end = std::min(n, (blk + 1) * kBlock);
        for (std::size_t i = blk * kBlock; i < end; ++i) {
          store_.v[i] += (hdt / store_.mass[i]) * store_.f[i];
          store_.x[i] += dt * store_.v[i];
          store_.omega[i] += (hdt / store_.inertia[i]) * store_.torque[i];
          mx = std::max(mx, (store_.x[i] - store_.x_ref[i]).squaredNorm());
        }
        block_max_[blk] = mx;
      },
      1);
  max_disp2_ = 0;
  for (Real m : block_max_) max_disp2_ = std::max(max_disp2_, m);
  for (Wall& w : walls_) w.move(dt);
}

void DemSystem::integrate_second() {
  // The particles' half kick is fused into gather(); walls update their servo speed.
  for (Wall& w : walls_) w.update_servo(settings_.dt);
}

void DemSystem::check_setup() const {
  if (!(settings_.dt > 0))
    throw InputError("dem: no time step set (give one, or use recommend_time_step() from dem/time_step.hpp)");
}

void DemSystem::setup() {
  check_setup();
  if (needs_rebuild()) rebuild();
  compute_forces(false, false);
  for (Wall& w : walls_) w.update_servo(settings_.dt);
}

void DemSystem::step() {
  if (!forces_valid_) setup();
  integrate_first();
  if (needs_rebuild()) rebuild();
  compute_forces(true, true);
  integrate_second();
  ++step_;
  time_ += settings_.dt;
  if (overlap_alarm_.raised.exchange(false) || (settings_.watchdog_every > 0 && step_ % settings_.watchdog_every == 0))
    watchdog();
}

void DemSystem::run(Index nsteps) {
  for (Index s = 0; s < nsteps; ++s) step();
}

// ---------------------------------------------------------------- watchdog

void DemSystem::watchdog() {
  const std::size_t n = store_.size();
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  // Per block: first offending particle (or n) and the reason.
  std::vector<std::int64_t> first(nb, static_cast<std::int64_t>(n));
  std::vector<int> why(nb, 0);
  const Real dt = settings_.dt;
  const Real ovr = settings_.max_overlap_ratio, mot = settings_.max_motion_ratio;
  parallel_for(
      nb,
      [&](std::size_t blk) {
        const std::size_t end = std::min(n, (blk + 1) * kBlock);
        for (std::size_t i = blk * kBlock; i < end; ++i) {
          int reason = 0;
          const Real ri = store_.radius[i];
          if (!store_.x[i].allFinite() || !store_.v[i].allFinite() || !store_.f[i].allFinite() ||
              !store_.omega[i].allFinite())
            reason = 1;
          else if (store_.v[i].norm() * dt > mot * ri)
            reason = 2;
          else {
            for (std::int32_t p = pairs_.start[i]; p < pairs_.start[i + 1] && !reason; ++p) {
              const std::size_t q = static_cast<std::size_t>(p);
              if (pairs_.rec[q].dn > ovr * std::min(ri, store_.radius[static_cast<std::size_t>(pairs_.j[q])])) reason = 3;
            }
            for (std::int32_t k = wcl_.p_start.empty() ? 0 : wcl_.p_start[i];
                 !wcl_.p_start.empty() && k < wcl_.p_start[i + 1] && !reason; ++k)
              if (wcl_.dn[static_cast<std::size_t>(wcl_.p_list[static_cast<std::size_t>(k)])] > ovr * ri) reason = 4;
          }
          if (reason) {
            first[blk] = static_cast<std::int64_t>(i);
            why[blk] = reason;
            return;
          }
        }
      },
      1);
  // Kinetic energy growth (fixed-order sum).
  {
    struct KeMax {
      Real ke = 0, ratio = 0;
      KeMax& operator+=(const KeMax& o) { ke += o.ke; ratio = std::max(ratio, o.ratio); return *this; }
    };
    const KeMax km = deterministic_sum<KeMax>(n, [&](std::size_t i) {
      return KeMax{0.5 * store_.mass[i] * store_.v[i].squaredNorm() + 0.5 * store_.inertia[i] * store_.omega[i].squaredNorm(),
                   store_.v[i].norm() * dt / store_.radius[i]};
    });
    if (last_ke_ > 0 && km.ke > settings_.ke_growth_factor * last_ke_ && km.ratio > 0.005)
      ++ke_growth_run_;
    else
      ke_growth_run_ = 0;
    last_ke_ = km.ke;
    if (settings_.ke_growth_checks > 0 && ke_growth_run_ >= settings_.ke_growth_checks) {
      std::ostringstream m;
      m << "dem watchdog: step " << step_ << " (t = " << time_ << " s): the kinetic energy grew by more than a factor "
        << settings_.ke_growth_factor << " at each of the last " << ke_growth_run_ << " checks (every "
        << settings_.watchdog_every << " steps; now " << km.ke << " J, fastest particle " << 100 * km.ratio
        << "% of its radius per step). Likely cause: the time step dt = " << dt
        << " s is above the stability limit of the damped multi-contact system. Remedy: reduce dt "
           "(recommend_time_step() gives the limit).";
      throw WatchdogError(m.str());
    }
  }
  for (std::size_t blk = 0; blk < nb; ++blk) {
    if (first[blk] == static_cast<std::int64_t>(n)) continue;
    const std::size_t i = static_cast<std::size_t>(first[blk]);
    std::ostringstream m;
    m << "dem watchdog: step " << step_ << " (t = " << time_ << " s): particle id " << store_.id[i] << " at "
      << vec_str(store_.x[i]) << " m: ";
    switch (why[blk]) {
      case 1: m << "non-finite position, velocity, angular velocity or force"; break;
      case 2:
        m << "moves " << store_.v[i].norm() * dt / store_.radius[i] << " radii per step (|v| = " << store_.v[i].norm()
          << " m/s; limit " << mot << ")";
        break;
      case 3: m << "overlaps a neighbour by more than " << 100 * ovr << "% of the smaller radius"; break;
      default: m << "overlaps a wall by more than " << 100 * ovr << "% of its radius"; break;
    }
    m << ". Likely cause: the time step dt = " << dt
      << " s is too large for the contact stiffness and damping of a dense pack (the explicit stability limit "
         "falls with coordination number and damping), or walls/servos compress too fast. Remedy: reduce dt "
         "(recommend_time_step() gives the limit), lower wall speeds or the servo gain, or check "
         "Young's modulus and restitution.";
    throw WatchdogError(m.str());
  }
}

// ---------------------------------------------------------------- checkpoints

namespace {
void put3(std::vector<Real>& out, const Vec3& v) { out.insert(out.end(), {v.x(), v.y(), v.z()}); }
Vec3 get3(const std::vector<Real>& in, std::size_t k) { return {in[3 * k], in[3 * k + 1], in[3 * k + 2]}; }
}  // namespace

DemState DemSystem::state() const {
  DemState s;
  s.step = step_;
  s.time = time_;
  s.next_id = next_id_;
  s.id = store_.id;
  s.type = store_.type;
  s.radius = store_.radius;
  s.mass = store_.mass;
  s.inertia = store_.inertia;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    put3(s.x, store_.x[i]);
    put3(s.v, store_.v[i]);
    put3(s.omega, store_.omega[i]);
    put3(s.f, store_.f[i]);
    put3(s.torque, store_.torque[i]);
    put3(s.x_ref, store_.x_ref[i]);
  }
  if (pairs_.start.size() == store_.size() + 1) {
    for (std::size_t i = 0; i < store_.size(); ++i)
      for (std::int32_t p = pairs_.start[i]; p < pairs_.start[i + 1]; ++p) {
        const std::size_t q = static_cast<std::size_t>(p);
        if (pairs_.rec[q].dn <= 0 && pairs_.shear[q].squaredNorm() == 0) continue;
        s.contact_ids.push_back(store_.id[i]);
        s.contact_ids.push_back(store_.id[static_cast<std::size_t>(pairs_.j[q])]);
        put3(s.contact_shear, pairs_.shear[q]);
        put3(s.contact_force, pairs_.rec[q].f);
        put3(s.contact_tor, pairs_.rec[q].tor);
        s.contact_dn.push_back(pairs_.rec[q].dn);
      }
  }
  for (std::size_t w = 0; w + 1 < wcl_.wall_start.size() && w < walls_.size(); ++w)
    for (std::int32_t e = wcl_.wall_start[w]; e < wcl_.wall_start[w + 1]; ++e) {
      const std::size_t q = static_cast<std::size_t>(e);
      if (wcl_.dn[q] <= 0 && wcl_.shear[q].squaredNorm() == 0) continue;
      s.wall_contact_ids.push_back(store_.id[static_cast<std::size_t>(wcl_.particle[q])]);
      s.wall_contact_ids.push_back(walls_[w].id);
      put3(s.wall_contact_shear, wcl_.shear[q]);
      put3(s.wall_contact_force, wcl_.force[q]);
      put3(s.wall_contact_torque_p, wcl_.torque_p[q]);
      put3(s.wall_contact_torque_w, wcl_.torque_w[q]);
      s.wall_contact_dn.push_back(wcl_.dn[q]);
    }
  for (const Wall& w : walls_) {
    s.wall_ids.push_back(w.id);
    put3(s.wall_origin, w.origin);
    put3(s.wall_velocity, w.velocity);
    put3(s.wall_moved, w.moved);
    put3(s.wall_force, w.force);
    put3(s.wall_torque, w.torque);
  }
  for (const LostParticle& l : lost_) s.lost_ids.push_back(l.id);
  return s;
}

void DemSystem::set_state(const DemState& s) {
  const std::size_t n = s.id.size();
  auto need = [&](std::size_t got, std::size_t want, const char* what) {
    if (got != want)
      throw InputError(std::string("dem: checkpoint state field '") + what + "' has " + std::to_string(got) +
                       " values, expected " + std::to_string(want));
  };
  need(s.type.size(), n, "type");
  need(s.radius.size(), n, "radius");
  need(s.mass.size(), n, "mass");
  need(s.inertia.size(), n, "inertia");
  for (auto* f : {&s.x, &s.v, &s.omega, &s.f, &s.torque, &s.x_ref}) need(f->size(), 3 * n, "x/v/omega/f/torque/x_ref");
  const std::size_t nc = s.contact_ids.size() / 2;
  need(s.contact_shear.size(), 3 * nc, "contact_shear");
  need(s.contact_force.size(), 3 * nc, "contact_force");
  need(s.contact_tor.size(), 3 * nc, "contact_tor");
  need(s.contact_dn.size(), nc, "contact_dn");
  const std::size_t nwc = s.wall_contact_ids.size() / 2;
  need(s.wall_contact_shear.size(), 3 * nwc, "wall_contact_shear");
  need(s.wall_contact_dn.size(), nwc, "wall_contact_dn");
  need(s.wall_ids.size(), walls_.size(), "wall_ids (the scene must define the same walls)");
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].id != s.wall_ids[w]) throw InputError("dem: checkpoint walls differ from the scene's walls");

  store_ = ParticleStore{};
  id_set_valid_ = false;
  store_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    store_.id.push_back(s.id[i]);
    store_.type.push_back(s.type[i]);
    store_.radius.push_back(s.radius[i]);
    store_.mass.push_back(s.mass[i]);
    store_.inertia.push_back(s.inertia[i]);
    store_.x.push_back(get3(s.x, i));
    store_.v.push_back(get3(s.v, i));
    store_.omega.push_back(get3(s.omega, i));
    store_.f.push_back(get3(s.f, i));
    store_.torque.push_back(get3(s.torque, i));
    store_.x_ref.push_back(get3(s.x_ref, i));
  }
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    walls_[w].origin = get3(s.wall_origin, w);
    walls_[w].velocity = get3(s.wall_velocity, w);
    walls_[w].moved = get3(s.wall_moved, w);
    walls_[w].force = get3(s.wall_force, w);
    walls_[w].torque = get3(s.wall_torque, w);
  }
  step_ = s.step;
  time_ = s.time;
  next_id_ = s.next_id;
  lost_.clear();
  for (Index id : s.lost_ids) lost_.push_back({id, Vec3::Zero(), -1});

  // Lists as they were built at the last rebuild: from x_ref and the wall origins then.
  bin(store_.x_ref);
  std::vector<Vec3> origins;
  for (const Wall& w : walls_) origins.push_back(w.origin - w.moved);
  build_lists(store_.x_ref, origins);
  // Contact state by ids.
  struct Full { std::uint64_t key; std::size_t k; };
  std::vector<Full> idx(nc);
  for (std::size_t k = 0; k < nc; ++k) idx[k] = {pair_key(s.contact_ids[2 * k], s.contact_ids[2 * k + 1]), k};
  std::sort(idx.begin(), idx.end(), [](const Full& a, const Full& b) { return a.key < b.key; });
  for (std::size_t i = 0; i < n; ++i) {
    const Index a = store_.id[i];
    for (std::int32_t p = pairs_.start[i]; p < pairs_.start[i + 1]; ++p) {
      const std::size_t q = static_cast<std::size_t>(p);
      const Index b = store_.id[static_cast<std::size_t>(pairs_.j[q])];
      const std::uint64_t key = pair_key(a, b);
      auto it = std::lower_bound(idx.begin(), idx.end(), key, [](const Full& e, std::uint64_t kk) { return e.key < kk; });
      if (it == idx.end() || it->key != key) continue;
      const std::size_t k = it->k;
      const bool same = s.contact_ids[2 * k] == a;
      const Real sg = same ? 1.0 : -1.0;
      pairs_.shear[q] = sg * get3(s.contact_shear, k);
      pairs_.rec[q] = {sg * get3(s.contact_force, k), get3(s.contact_tor, k), s.contact_dn[k]};
    }
  }
  std::vector<Full> widx(nwc);
  for (std::size_t k = 0; k < nwc; ++k) widx[k] = {wall_key(s.wall_contact_ids[2 * k], s.wall_contact_ids[2 * k + 1]), k};
  std::sort(widx.begin(), widx.end(), [](const Full& a, const Full& b) { return a.key < b.key; });
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::int32_t e = wcl_.wall_start[w]; e < wcl_.wall_start[w + 1]; ++e) {
      const std::size_t q = static_cast<std::size_t>(e);
      const std::uint64_t key = wall_key(store_.id[static_cast<std::size_t>(wcl_.particle[q])], walls_[w].id);
      auto it = std::lower_bound(widx.begin(), widx.end(), key, [](const Full& x, std::uint64_t kk) { return x.key < kk; });
      if (it == widx.end() || it->key != key) continue;
      const std::size_t k = it->k;
      wcl_.shear[q] = get3(s.wall_contact_shear, k);
      if (s.wall_contact_force.size() == 3 * nwc) wcl_.force[q] = get3(s.wall_contact_force, k);
      if (s.wall_contact_torque_p.size() == 3 * nwc) wcl_.torque_p[q] = get3(s.wall_contact_torque_p, k);
      if (s.wall_contact_torque_w.size() == 3 * nwc) wcl_.torque_w[q] = get3(s.wall_contact_torque_w, k);
      wcl_.dn[q] = s.wall_contact_dn[k];
    }
  // Displacement since that build, for the rebuild criterion.
  max_disp2_ = 0;
  for (std::size_t i = 0; i < n; ++i) max_disp2_ = std::max(max_disp2_, (store_.x[i] - store_.x_ref[i]).squaredNorm());
  rebuild_requested_ = false;
  forces_valid_ = true;
}

std::size_t DemSystem::bytes() const {
  return store_.bytes() + pairs_.bytes() + wcl_.bytes() + cap_bytes(cell_start_) + cap_bytes(cell_list_) +
         cap_bytes(particle_cell_) + cap_bytes(block_max_);
}

}  // namespace softsand::dem
