#include "dem/insertion.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "dem/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace softsand::dem {

void SizeDistribution::validate() const {
  switch (kind) {
    case Kind::fixed:
      if (!(diameter > 0)) throw InputError("dem: insertion diameter must be > 0");
      break;
    case Kind::uniform:
      if (!(min > 0 && max >= min)) throw InputError("dem: uniform diameters need 0 < min <= max");
      break;
    case Kind::truncated_normal:
      if (!(min > 0 && max > min && sd > 0)) throw InputError("dem: truncated normal diameters need 0 < min < max, sd > 0");
      break;
  }
}

Real draw_diameter(const SizeDistribution& d, std::uint64_t seed, std::uint64_t k) {
  const CounterRng rng(seed, 101);
  switch (d.kind) {
    case SizeDistribution::Kind::fixed: return d.diameter;
    case SizeDistribution::Kind::uniform: return d.min + (d.max - d.min) * rng.uniform(k);
    case SizeDistribution::Kind::truncated_normal:
      // Rejection from the parent normal; bounded, then fall back to inverse-free clamping
      // (unreachable for any sensible distribution: acceptance is ~0.9 for the paper's).
      for (std::uint64_t a = 0; a < 1000; ++a) {
        const Real x = d.mean + d.sd * rng.normal(k * 1000 + a);
        if (x >= d.min && x <= d.max) return x;
      }
      return std::clamp(d.mean, d.min, d.max);
  }
  return d.diameter;
}

std::vector<Index> insert_particles(DemSystem& s, const InsertionSpec& spec) {
  spec.size.validate();
  if (spec.count < 0) throw InputError("dem: insertion count must be >= 0");
  if (spec.max_attempts < 1) throw InputError("dem: insertion max_attempts must be >= 1");
  const std::size_t n = static_cast<std::size_t>(spec.count);
  std::vector<Real> diam(n);
  for (std::size_t k = 0; k < n; ++k) diam[k] = draw_diameter(spec.size, spec.seed, k);
  Real solid = 0;
  for (Real d : diam) solid += std::numbers::pi / 6 * d * d * d;
  const Real frac = solid / spec.region.volume();
  std::ostringstream what;
  what.precision(4);
  what << "dem: inserting " << n << " particles (solid fraction " << frac << " of the region) in "
       << spec.region.describe();
  if (frac > 0.45)
    throw InputError(what.str() + ": random insertion cannot reach a solid fraction above about 0.38; use a larger "
                                  "region or fewer particles, and compact afterwards (walls, servo or radius growth)");
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return diam[a] > diam[b]; });

  // Hash grid of all present particles (cell = largest diameter), with periodic wrapping.
  const Domain& dom = s.domain();
  const ParticleStore& P = s.particles();
  Real dmax = spec.size.max_diameter();
  for (Real r : P.radius) dmax = std::max(dmax, 2 * r);
  const Real cell = dmax + spec.min_gap;
  const Vec3 L = dom.length();
  std::array<long long, 3> nper{};
  for (int a = 0; a < 3; ++a) nper[a] = std::max<long long>(1, static_cast<long long>(std::floor(L[a] / cell)));
  auto cell_of = [&](const Vec3& x, int a) {
    long long c = static_cast<long long>(std::floor((x[a] - dom.lo[a]) / cell));
    if (dom.periodic[a]) c = ((c % nper[a]) + nper[a]) % nper[a];
    return c;
  };
  auto key = [](long long a, long long b, long long c) {
    return (static_cast<std::uint64_t>(a + (1 << 20)) << 42) ^ (static_cast<std::uint64_t>(b + (1 << 20)) << 21) ^
           static_cast<std::uint64_t>(c + (1 << 20));
  };
  struct Sphere { Vec3 x; Real r; };
  std::vector<Sphere> spheres;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  auto add_sphere = [&](const Vec3& x, Real r) {
    spheres.push_back({x, r});
    grid[key(cell_of(x, 0), cell_of(x, 1), cell_of(x, 2))].push_back(spheres.size() - 1);
  };
  for (std::size_t i = 0; i < P.size(); ++i) add_sphere(P.x[i], P.radius[i]);
  auto min_image = [&](Vec3 d) {
    for (int a = 0; a < 3; ++a)
      if (dom.periodic[a]) d[a] -= L[a] * std::round(d[a] / L[a]);
    return d;
  };
  auto free_at = [&](const Vec3& x, Real r) {
    const long long c0 = cell_of(x, 0), c1 = cell_of(x, 1), c2 = cell_of(x, 2);
    for (long long dz = -1; dz <= 1; ++dz)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dx = -1; dx <= 1; ++dx) {
          long long a = c0 + dx, b = c1 + dy, c = c2 + dz;
          if (dom.periodic[0]) a = ((a % nper[0]) + nper[0]) % nper[0];
          if (dom.periodic[1]) b = ((b % nper[1]) + nper[1]) % nper[1];
          if (dom.periodic[2]) c = ((c % nper[2]) + nper[2]) % nper[2];
          auto it = grid.find(key(a, b, c));
          if (it == grid.end()) continue;
          for (std::size_t k : it->second) {
            const Real lim = r + spheres[k].r + spec.min_gap;
            if (min_image(x - spheres[k].x).squaredNorm() < lim * lim) return false;
          }
        }
    return true;
  };

  const CounterRng rng(spec.seed, 202);
  const Vec3 blo = spec.region.bbox_lo(), bhi = spec.region.bbox_hi();
  std::vector<Index> ids;
  ids.reserve(n);
  for (std::size_t rank = 0; rank < n; ++rank) {
    const std::size_t k = order[rank];
    const Real r = 0.5 * diam[k];
    bool placed = false;
    for (int a = 0; a < spec.max_attempts && !placed; ++a) {
      const std::uint64_t c = (static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(spec.max_attempts) +
                               static_cast<std::uint64_t>(a)) * 3;
      const Vec3 x(blo.x() + (bhi.x() - blo.x()) * rng.uniform(c), blo.y() + (bhi.y() - blo.y()) * rng.uniform(c + 1),
                   blo.z() + (bhi.z() - blo.z()) * rng.uniform(c + 2));
      if (spec.region.signed_distance(x) < r) continue;
      if (spec.exclude && spec.exclude->signed_distance(x) > -r) continue;
      bool in_domain = true;
      for (int ax = 0; ax < 3; ++ax)
        if (!dom.periodic[ax] && (x[ax] - r < dom.lo[ax] || x[ax] + r > dom.hi[ax])) in_domain = false;
      if (!in_domain || !free_at(x, r)) continue;
      add_sphere(x, r);
      ids.push_back(s.add_particle(-1, spec.type, x, r, spec.velocity));
      placed = true;
    }
    if (!placed) {
      std::ostringstream m;
      m << what.str() << ": particle " << rank + 1 << " (diameter " << diam[k] << " m) found no free position in "
        << spec.max_attempts << " attempts after " << rank
        << " were placed. Use a larger region, fewer or smaller particles, or insert in several stages and compact "
           "in between.";
      throw InputError(m.str());
    }
  }
  return ids;
}

}  // namespace softsand::dem
