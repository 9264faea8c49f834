#include "dem/measure.hpp"

#include "core/parallel.hpp"
#include "dem/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace softsand::dem {

namespace {
struct Pair2 {
  Real a = 0, b = 0;
  Pair2& operator+=(const Pair2& o) { a += o.a; b += o.b; return *this; }
};
}  // namespace

RadiusStats radius_stats(const std::vector<Real>& radius) {
  RadiusStats r;
  if (radius.empty()) return r;
  r.min = radius[0];
  Real sum = 0;
  for (Real x : radius) {  // in index order: the same bits wherever it is asked
    r.min = std::min(r.min, x);
    sum += x;
  }
  r.mean = sum / Real(radius.size());
  return r;
}

KineticEnergy kinetic_energy(const DemSystem& s) {
  const ParticleStore& p = s.particles();
  const Pair2 e = deterministic_sum<Pair2>(p.size(), [&](std::size_t i) {
    return Pair2{0.5 * p.mass[i] * p.v[i].squaredNorm(), 0.5 * p.inertia[i] * p.omega[i].squaredNorm()};
  });
  return {e.a, e.b};
}

Real max_speed(const DemSystem& s) {
  Real m = 0;
  for (const Vec3& v : s.particles().v) m = std::max(m, v.norm());
  return m;
}

Real elastic_energy(const DemSystem& s) {
  const ParticleStore& p = s.particles();
  const PairList& L = s.pairs();
  const WallContactList& W = s.wall_contacts();
  const MaterialTable& mt = s.materials();
  return visit_normal(s.settings().contact, [&]<class N>(std::type_identity<N>) {
    const Real pp = deterministic_sum<Real>(p.size(), [&](std::size_t i) {
      Real e = 0;
      for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) {
        const std::size_t q = static_cast<std::size_t>(k);
        if (L.rec[q].dn <= 0) continue;
        const std::size_t j = static_cast<std::size_t>(L.j[q]);
        const Real reff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        e += N::energy(mt.pp(static_cast<std::size_t>(p.type[i]), static_cast<std::size_t>(p.type[j])), reff, L.rec[q].dn);
      }
      return e;
    });
    Real pw = 0;
    for (std::size_t w = 0; w < s.walls().size(); ++w)
      for (std::int32_t k = W.wall_start[w]; k < W.wall_start[w + 1]; ++k) {
        const std::size_t q = static_cast<std::size_t>(k);
        if (W.dn[q] <= 0) continue;
        const std::size_t i = static_cast<std::size_t>(W.particle[q]);
        pw += N::energy(mt.pw(static_cast<std::size_t>(p.type[i]), static_cast<std::size_t>(s.walls()[w].material_type)),
                        p.radius[i], W.dn[q]);
      }
    return pp + pw;
  });
}

std::vector<int> coordination_numbers(const DemSystem& s, bool include_walls) {
  const std::size_t n = s.particles().size();
  const PairList& L = s.pairs();
  const WallContactList& W = s.wall_contacts();
  std::vector<int> z(n, 0);
  if (L.start.size() != n + 1) return z;
  parallel_for(n, [&](std::size_t i) {
    int c = 0;
    for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) c += L.rec[static_cast<std::size_t>(k)].dn > 0;
    for (std::int32_t k = L.rev_start[i]; k < L.rev_start[i + 1]; ++k)
      c += L.rec[static_cast<std::size_t>(L.rev[static_cast<std::size_t>(k)])].dn > 0;
    if (include_walls && W.p_start.size() == n + 1)
      for (std::int32_t k = W.p_start[i]; k < W.p_start[i + 1]; ++k)
        c += W.dn[static_cast<std::size_t>(W.p_list[static_cast<std::size_t>(k)])] > 0;
    z[i] = c;
  });
  return z;
}

CoordinationStats mean_coordination(const DemSystem& s, int rattler_threshold, bool include_walls) {
  const std::vector<int> z = coordination_numbers(s, include_walls);
  CoordinationStats st;
  if (z.empty()) return st;
  long long sum = 0, sum_nr = 0, n_nr = 0;
  for (int c : z) {
    sum += c;
    if (c >= rattler_threshold) {
      sum_nr += c;
      ++n_nr;
    }
  }
  st.mean_all = static_cast<Real>(sum) / static_cast<Real>(z.size());
  st.mean_non_rattlers = n_nr ? static_cast<Real>(sum_nr) / static_cast<Real>(n_nr) : 0.0;
  st.rattlers = static_cast<Index>(z.size()) - n_nr;
  for (const PairList::Rec& r : s.pairs().rec) st.contacts += r.dn > 0;
  return st;
}

std::vector<Mat3> particle_stress(const DemSystem& s) {
  const ParticleStore& p = s.particles();
  const PairList& L = s.pairs();
  const std::size_t n = p.size();
  std::vector<Mat3> S(n, Mat3::Zero());
  if (L.start.size() != n + 1) return S;
  // Owner of each pair, for the reverse side (r^ic and f^ic of the partner).
  std::vector<std::int32_t> owner(L.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) owner[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
  parallel_for(n, [&](std::size_t i) {
    Mat3 acc = Mat3::Zero();
    auto add = [&](std::size_t o, std::size_t q) {
      if (L.rec[q].dn <= 0) return;
      const Vec3 d = s.pair_vector(o, q);  // from the partner (image) to the owner
      const Vec3& F = L.rec[q].f;          // on the owner
      if (F.dot(d) <= 0) return;           // net attractive: not counted
      acc -= d * F.transpose();            // r^ic f^ic is -d F for both sides
    };
    for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) add(i, static_cast<std::size_t>(k));
    for (std::int32_t k = L.rev_start[i]; k < L.rev_start[i + 1]; ++k) {
      const std::size_t q = static_cast<std::size_t>(L.rev[static_cast<std::size_t>(k)]);
      add(static_cast<std::size_t>(owner[q]), q);
    }
    const Real vol = (4.0 / 3.0) * std::numbers::pi * std::pow(p.radius[i], 3);
    S[i] = (-0.5 / vol) * acc;
  });
  return S;
}

Real mean_stress_trace(const DemSystem& s) {
  const std::vector<Mat3> S = particle_stress(s);
  if (S.empty()) return 0.0;
  const Real sum = deterministic_sum<Real>(S.size(), [&](std::size_t i) { return S[i].trace(); });
  return sum / static_cast<Real>(S.size());
}

namespace {
// Fixed lattice of points inside the unit sphere (for cut spheres).
const std::vector<Vec3>& unit_sphere_points() {
  static const std::vector<Vec3> pts = [] {
    std::vector<Vec3> v;
    const int m = 20;
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b)
        for (int c = 0; c < m; ++c) {
          const Vec3 q((a + 0.5) / m * 2 - 1, (b + 0.5) / m * 2 - 1, (c + 0.5) / m * 2 - 1);
          if (q.squaredNorm() <= 1.0) v.push_back(q);
        }
    return v;
  }();
  return pts;
}
}  // namespace

Real packing_fraction(const DemSystem& s, const Region& region) {
  const ParticleStore& p = s.particles();
  const std::vector<Vec3>& pts = unit_sphere_points();
  const Domain& dom = s.domain();
  const Vec3 L = dom.length();
  const bool periodic = dom.any_periodic();
  const Real solid = deterministic_sum<Real>(p.size(), [&](std::size_t i) {
    const Real r = p.radius[i];
    const Real vol = (4.0 / 3.0) * std::numbers::pi * r * r * r;
    const Real sd = region.signed_distance(p.x[i]);
    if (sd >= r) return vol;
    if (sd <= -r && !periodic) return 0.0;
    std::size_t in = 0;
    for (const Vec3& q : pts) {
      Vec3 y = p.x[i] + r * q;
      for (int a = 0; a < 3; ++a)  // periodic images: the part beyond a periodic face is inside on the other side
        if (dom.periodic[a]) y[a] -= L[a] * std::floor((y[a] - dom.lo[a]) / L[a]);
      in += region.contains(y);
    }
    return vol * static_cast<Real>(in) / static_cast<Real>(pts.size());
  });
  return solid / region.volume();
}

bool is_static(const DemSystem& s, const StaticCriterion& c) {
  if (kinetic_energy(s).total() > c.max_kinetic_energy) return false;
  if (c.max_speed > 0 && max_speed(s) > c.max_speed) return false;
  return true;
}

}  // namespace softsand::dem
