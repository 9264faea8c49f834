#include "coupling/particle_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include <Eigen/Geometry>

#include "core/parallel.hpp"

namespace softsand::coupling {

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
  first_.assign(std::size_t(padded_), 0);
  count_.assign(std::size_t(padded_), 0);
  eps_sum_.assign(std::size_t(padded_), 0.0);
  s_b_.assign(std::size_t(padded_), -1.0);
  for (auto* v : {&s_usx_, &s_usy_, &s_usz_, &s_fx_, &s_fy_, &s_fz_}) v->assign(std::size_t(padded_), 0.0);
}

void ParticleMap::map_particle(std::size_t, const Vec3& x, double radius, std::vector<CellCover>& out) const {
  out.clear();
  const Vec3 p = (x - opt_.origin) / opt_.dx;
  sphere_cover({p.x(), p.y(), p.z()}, radius / opt_.dx, grid_, opt_.samples, out);
  std::erase_if(out, [&](const CellCover& c) {
    return lat_.flag(c.ijk[0], c.ijk[1], c.ijk[2]) != lbm::fluid_flag;
  });
}

Index ParticleMap::update(const dem::ParticleStore& p, double tau) {
  const std::size_t n = p.size();
  bool periodic_changed = false;
  for (int a = 0; a < 3; ++a)
    if (grid_.periodic[a] != lat_.periodic(a)) {
      grid_.periodic[a] = lat_.periodic(a);
      periodic_changed = true;
    }
  if (ids_ != p.id || periodic_changed) {  // new, reordered or deleted particles: map all again  // new, reordered or deleted particles: map all again
    ids_ = p.id;
    x_mapped_.assign(n, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    r_mapped_.assign(n, 0.0);
    covers_.assign(n, {});
  }
  std::vector<char> changed(n, 0);
  const double remap2 = opt_.remap_distance * opt_.remap_distance * opt_.dx * opt_.dx;
  parallel_for(
      n,
      [&](std::size_t i) {
        const bool moved = remap2 > 0 ? !((p.x[i] - x_mapped_[i]).squaredNorm() <= remap2) : !(p.x[i] == x_mapped_[i]);
        if (moved || p.radius[i] != r_mapped_[i]) {
          map_particle(i, p.x[i], p.radius[i], covers_[i]);
          x_mapped_[i] = p.x[i];
          r_mapped_[i] = p.radius[i];
          changed[i] = 1;
        }
      },
      16);
  Index count = 0;
  for (char c : changed) count += c;
  if (count > 0 || tau != tau_ || p_start_.size() != n + 1) rebuild_tables(tau);
  return count;
}

void ParticleMap::restore(const dem::ParticleStore& p, const std::vector<Vec3>& mapped, double tau) {
  if (mapped.size() != p.size()) throw InputError("coupling checkpoint: mapped positions do not match the particles");
  for (int a = 0; a < 3; ++a) grid_.periodic[a] = lat_.periodic(a);
  ids_ = p.id;
  x_mapped_ = mapped;
  r_mapped_ = p.radius;
  covers_.assign(p.size(), {});
  parallel_for(p.size(), [&](std::size_t i) { map_particle(i, x_mapped_[i], r_mapped_[i], covers_[i]); }, 16);
  rebuild_tables(tau);
}

void ParticleMap::rebuild_tables(double tau) {
  tau_ = tau;
  const std::size_t n = covers_.size();
  // particle-major flat arrays
  p_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) p_start_[i + 1] = p_start_[i] + std::int32_t(covers_[i].size());
  const std::size_t m = std::size_t(p_start_[n]);
  p_cell_.resize(m);
  p_eps_.resize(m);
  p_rx_.resize(m);
  p_ry_.resize(m);
  p_rz_.resize(m);
  p_pos_.resize(m);
  parallel_for(
      n,
      [&](std::size_t i) {
        std::size_t k = std::size_t(p_start_[i]);
        for (const CellCover& c : covers_[i]) {
          p_cell_[k] = lat_.index(c.ijk[0], c.ijk[1], c.ijk[2]);
          p_eps_[k] = c.eps;
          p_rx_[k] = c.rx;
          p_ry_[k] = c.ry;
          p_rz_[k] = c.rz;
          ++k;
        }
      },
      64);
  // cell-major: counting sort over the covered cells only, entries of a cell in particle
  // order (eps sums in particle-major order, as B needs them)
  for (const Index c : covered_) {
    count_[std::size_t(c)] = 0;
    eps_sum_[std::size_t(c)] = 0.0;
  }
  covered_.clear();
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t c = std::size_t(p_cell_[k]);
    if (count_[c]++ == 0) covered_.push_back(Index(c));
    eps_sum_[c] += p_eps_[k];
  }
  std::int32_t next = 0;
  for (const Index c : covered_) {
    first_[std::size_t(c)] = next;
    next += count_[std::size_t(c)];
  }
  c_particle_.resize(m);
  c_slot_.resize(m);
  // kernel slots: the dense slots of the previous single-entry cells back to "no entry"
  for (const Index slot : p_slot_)
    if (slot < padded_) {
      const std::size_t c = std::size_t(slot);
      s_b_[c] = -1.0;
      s_usx_[c] = s_usy_[c] = s_usz_[c] = 0.0;
    }
  for (const Index c : multi_) s_b_[std::size_t(c)] = -1.0;
  p_slot_.resize(m);
  const std::size_t P = std::size_t(padded_);
  for (auto* v : {&s_b_, &s_usx_, &s_usy_, &s_usz_, &s_fx_, &s_fy_, &s_fz_}) {
    v->resize(P + m);
    std::fill(v->begin() + std::ptrdiff_t(P), v->end(), 0.0);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t k = p_start_[i]; k < p_start_[i + 1]; ++k) {
      const std::size_t cell = std::size_t(p_cell_[std::size_t(k)]);
      const std::int32_t pos = first_[cell]++;  // the cursor; set back below
      p_pos_[std::size_t(k)] = pos;
      c_particle_[std::size_t(pos)] = std::int32_t(i);
      const double sum = eps_sum_[cell];
      const double b = psm_weight(std::min(1.0, sum), tau, opt_.weighting);
      const Index slot = count_[cell] == 1 ? Index(cell) : padded_ + Index(pos);
      p_slot_[std::size_t(k)] = slot;
      c_slot_[std::size_t(pos)] = slot;
      s_b_[std::size_t(slot)] = b * p_eps_[std::size_t(k)] / sum;
    }
  multi_.clear();
  for (const Index c : covered_) {
    first_[std::size_t(c)] -= count_[std::size_t(c)];
    if (count_[std::size_t(c)] > 1) {
      multi_.push_back(c);
      s_b_[std::size_t(c)] = -2.0;  // the dense kernel hands these cells to the exact per-entry code
    }
  }
  std::sort(multi_.begin(), multi_.end());
  velocities_valid_ = false;
}

void ParticleMap::set_solid_velocities(const dem::ParticleStore& p, double dt) {
  const double s = dt / opt_.dx;
  const std::size_t n = covers_.size();
  if (!velocities_valid_ || dt != dt_set_ || v_set_.size() != n) {
    velocities_valid_ = false;
    v_set_.assign(n, Vec3::Zero());
    w_set_.assign(n, Vec3::Zero());
  }
  const bool valid = velocities_valid_;
  parallel_for(
      n,
      [&](std::size_t i) {
        // The same inputs give the same bits: a particle whose v and omega did not change
        // (fixed beds) keeps what its slots hold.
        if (valid && std::memcmp(p.v[i].data(), v_set_[i].data(), sizeof(Vec3)) == 0 &&
            std::memcmp(p.omega[i].data(), w_set_[i].data(), sizeof(Vec3)) == 0)
          return;
        v_set_[i] = p.v[i];
        w_set_[i] = p.omega[i];
        const Vec3 v = p.v[i] * s, w = p.omega[i] * dt;
        for (std::int32_t k = p_start_[i]; k < p_start_[i + 1]; ++k) {
          const std::size_t e = std::size_t(k);
          const Vec3 r(p_rx_[e], p_ry_[e], p_rz_[e]);
          const Vec3 u = v + w.cross(r);
          const std::size_t slot = std::size_t(p_slot_[e]);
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
  const std::size_t n = covers_.size();
  force.assign(n, Vec3::Zero());
  torque.assign(n, Vec3::Zero());
  parallel_for(
      n,
      [&](std::size_t i) {
        Vec3 F = Vec3::Zero(), T = Vec3::Zero();
        for (std::int32_t k = p_start_[i]; k < p_start_[i + 1]; ++k) {
          const std::size_t e = std::size_t(k), slot = std::size_t(p_slot_[e]);
          const Vec3 f(s_fx_[slot], s_fy_[slot], s_fz_[slot]);
          F += f;
          T += Vec3(p_rx_[e], p_ry_[e], p_rz_[e]).cross(f);
        }
        force[i] = F * force_scale;
        torque[i] = T * (force_scale * opt_.dx);
      },
      16);
}

PsmTables ParticleMap::tables() {
  const std::ptrdiff_t P = std::ptrdiff_t(padded_);
  return {first_.data(),    count_.data(),    s_b_.data() + P,  s_usx_.data() + P, s_usy_.data() + P,
          s_usz_.data() + P, s_fx_.data() + P, s_fy_.data() + P, s_fz_.data() + P};
}

PsmDenseTables ParticleMap::dense_tables() {
  return {s_b_.data(), s_usx_.data(), s_usy_.data(), s_usz_.data(), s_fx_.data(), s_fy_.data(), s_fz_.data()};
}

std::vector<double> ParticleMap::cell_solid_fraction() const {
  const auto& s = lat_.size();
  std::vector<double> pad(std::size_t(lat_.padded_cells()), 0.0);
  for (std::size_t k = 0; k < p_cell_.size(); ++k) pad[std::size_t(p_cell_[k])] += p_eps_[k];
  std::vector<double> out;
  out.reserve(std::size_t(s.cells()));
  for (int k = 0; k < s.nz; ++k)
    for (int j = 0; j < s.ny; ++j)
      for (int i = 0; i < s.nx; ++i) out.push_back(std::min(1.0, pad[std::size_t(lat_.index(i, j, k))]));
  return out;
}

std::vector<double> ParticleMap::particle_volumes() const {
  std::vector<double> v(covers_.size(), 0.0);
  for (std::size_t i = 0; i < covers_.size(); ++i)
    for (const CellCover& c : covers_[i]) v[i] += c.eps;
  return v;
}

std::array<double, 3> ParticleMap::fluid_momentum_gain() const {
  std::array<double, 3> g{0, 0, 0};
  for (const Index slot : c_slot_) {  // cell-major entry order
    const std::size_t k = std::size_t(slot);
    g[0] -= s_fx_[k];
    g[1] -= s_fy_[k];
    g[2] -= s_fz_[k];
  }
  return g;
}

}  // namespace softsand::coupling
