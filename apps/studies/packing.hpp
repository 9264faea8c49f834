#pragma once
// Fixed test packings for the bench and the permeability checks: a jittered FCC (no DEM
// preparation) and a random dense pack densified by the DEM.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"
#include "dem/dem_system.hpp"
#include "dem/insertion.hpp"
#include "dem/time_step.hpp"

namespace softsand::coupling {

// Jittered FCC of n_cells^3 unit cells (4 spheres each) of diameter d at solid fraction
// phi (<= 0.74); each centre is displaced uniformly by up to 0.99 of the half gap / sqrt(3)
// per axis, so no two spheres touch. Sets box to the period. Ordered, not random: its
// permeability is not that of a random pack at the same porosity.
inline std::vector<Vec3> jittered_fcc(int n_cells, double d, double phi, std::uint32_t seed, double& box) {
  const double s = d * std::cbrt(0.74048 / phi);  // nearest-neighbour distance
  const double a = s * std::sqrt(2.0);
  box = a * n_cells;
  const double jit = 0.5 * (s - d) / std::sqrt(3.0) * 0.99;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jit, jit);
  const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  std::vector<Vec3> out;
  for (int k = 0; k < n_cells; ++k)
    for (int j = 0; j < n_cells; ++j)
      for (int i = 0; i < n_cells; ++i)
        for (const Vec3& b : basis) {
          const double x = u(rng), y = u(rng), z = u(rng);
          out.push_back((Vec3(i, j, k) + b + Vec3::Constant(0.25)) * a + Vec3(x, y, z));
        }
  return out;
}

// A random pack of spheres in a periodic cube, lengths in units of the pack's mean
// diameter (so that one pack can be laid on lattices of any resolution).
struct RandomPack {
  std::vector<Vec3> centre;       // in [0, box)
  std::vector<double> diameter;
  double box = 0;                 // period
  double mean_diameter_m = 0;     // SI mean diameter the lengths are scaled by
  double porosity = 0;            // 1 - sum of sphere volumes / box^3 (overlaps are counted twice)
  double max_overlap = 0;         // largest overlap / smaller diameter of the pair
  long dem_steps = 0;             // DEM steps of the densification
};

struct RandomPackSpec {
  int grains = 72;             // the period must hold 3 largest diameters (DEM grid): >= ~70 for the paper's sand
  double porosity = 0.4;
  dem::SizeDistribution size = dem::SizeDistribution::paper();
  std::uint64_t seed = 18;
  double start_solid_fraction = 0.3;  // random sequential addition (saturates near 0.38)
  int growth_increments = 400;        // radius growth in this many equal steps of the solid fraction
  int steps_per_increment = 40;       // DEM steps after each increment
  double overlap_tolerance = 1e-3;    // relaxation ends when every overlap / smaller diameter is below
  long max_relax_steps = 400000;      // DEM steps in all (growth included) before giving up
};

namespace detail {
inline Vec3 min_image(Vec3 d, double box) {
  for (int a = 0; a < 3; ++a) d[a] -= box * std::round(d[a] / box);
  return d;
}
inline double max_overlap_ratio(const std::vector<Vec3>& x, const std::vector<double>& r, double box) {
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double gap = min_image(x[i] - x[j], box).norm() - r[i] - r[j];
      worst = std::max(worst, -gap / (2 * std::min(r[i], r[j])));
    }
  return worst;
}
}  // namespace detail

// Random dense pack at a target porosity, by softsand's own DEM: the diameters are drawn
// from the size distribution (dem::draw_diameter), the period is set so that the spheres
// fill 1 - porosity of it, the spheres are placed at random without overlap (random
// sequential addition, largest first) at their diameters scaled down to start_solid_fraction,
// and the DEM then grows them to their full size in a periodic box with frictionless,
// strongly damped contacts and no gravity (the pack rearranges as it densifies, as in a
// Lubachevsky-Stillinger compression), and relaxes them until no overlap exceeds the
// tolerance. Frictionless: a porosity of 0.4 lies below the frictionless random close
// packing (~0.36), so the grains can always rearrange without lasting overlaps, and the
// geometry depends on the size distribution and porosity only, not on a contact law.
// Deterministic (counter-based random numbers, the DEM is thread-count independent).
// Throws InputError when the spheres cannot be placed or the relaxation does not end.
inline RandomPack random_dense_pack(const RandomPackSpec& spec) {
  if (spec.grains < 2) throw InputError("random_dense_pack: at least 2 grains");
  if (!(spec.porosity > 0.36 && spec.porosity < 1 - spec.start_solid_fraction))
    throw InputError("random_dense_pack: porosity must lie between 0.36 (random close packing) and 1 - the start "
                     "solid fraction");
  spec.size.validate();
  const std::size_t n = std::size_t(spec.grains);
  std::vector<double> d(n);
  double volume = 0, mean = 0;
  for (std::size_t k = 0; k < n; ++k) {
    d[k] = dem::draw_diameter(spec.size, spec.seed, k);
    volume += std::numbers::pi / 6 * d[k] * d[k] * d[k];
    mean += d[k] / double(n);
  }
  const double box = std::cbrt(volume / (1 - spec.porosity));
  const double s0 = std::cbrt(spec.start_solid_fraction / (1 - spec.porosity));

  // Random sequential addition at the reduced size, largest first.
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d[a] > d[b]; });
  const CounterRng rng(spec.seed, 303);
  std::vector<Vec3> x;
  std::vector<double> r;
  std::uint64_t counter = 0;
  for (std::size_t k : order) {
    const double rk = 0.5 * s0 * d[k];
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const Vec3 p(box * rng.uniform(counter), box * rng.uniform(counter + 1), box * rng.uniform(counter + 2));
      counter += 3;
      placed = true;
      for (std::size_t j = 0; j < x.size() && placed; ++j)
        if (detail::min_image(p - x[j], box).norm() < rk + r[j]) placed = false;
      if (placed) {
        x.push_back(p);
        r.push_back(rk);
      }
    }
    if (!placed) throw InputError("random_dense_pack: random sequential addition could not place every grain");
  }

  // DEM densification by radius growth, in SI units.
  dem::Domain dom;
  dom.hi = Vec3::Constant(box);
  dom.periodic = {true, true, true};
  dem::Material m;
  m.friction = 0;
  m.restitution = 0.1;
  dem::DemSettings ds;
  ds.skin = 0.02 * mean;
  dem::DemSystem sys(dom, dem::MaterialTable({m}), ds);
  for (std::size_t i = 0; i < n; ++i) sys.add_particle(-1, 0, x[i], r[i]);
  // The step for the full-size pack at a generous typical overlap (the growth overlaps
  // reach a few percent of a radius).
  dem::TimeStepOptions to;
  to.overlap_ratio = 0.05;
  const double dt = dem::recommend_time_step(dem::MaterialTable({m}), 0.5 * spec.size.min, 0.5 * mean, to).recommended;
  sys.set_time_step(dt);
  RandomPack pack;
  auto set_scale = [&](double s) {
    dem::ParticleStore& P = sys.particles_mut();
    for (std::size_t i = 0; i < n; ++i) {
      // ids follow the insertion order (largest first); the DEM may reorder its arrays
      const double ri = 0.5 * s * d[order[std::size_t(P.id[i])]];
      P.radius[i] = ri;
      P.mass[i] = dem::ParticleStore::sphere_mass(ri, m.density);
      P.inertia[i] = 0.4 * P.mass[i] * ri * ri;
      P.v[i] = Vec3::Zero();  // growth drives the rearrangement, not inertia
      P.omega[i] = Vec3::Zero();
    }
  };
  const double phi0 = spec.start_solid_fraction, phi1 = 1 - spec.porosity;
  for (int g = 1; g <= spec.growth_increments; ++g) {
    const double phi = phi0 + (phi1 - phi0) * g / spec.growth_increments;
    set_scale(std::cbrt(phi / phi1));
    sys.run(spec.steps_per_increment);
    pack.dem_steps += spec.steps_per_increment;
  }
  auto radii_and_centres = [&](std::vector<Vec3>& c, std::vector<double>& rr) {
    const dem::ParticleStore& P = sys.particles();
    c.assign(P.x.begin(), P.x.end());
    rr.assign(P.radius.begin(), P.radius.end());
  };
  std::vector<Vec3> c;
  std::vector<double> rr;
  radii_and_centres(c, rr);
  const int chunk = 200;
  while ((pack.max_overlap = detail::max_overlap_ratio(c, rr, box)) > spec.overlap_tolerance) {
    if (pack.dem_steps > spec.max_relax_steps)
      throw InputError("random_dense_pack: the pack did not relax below the overlap tolerance");
    set_scale(1);
    sys.run(chunk);
    pack.dem_steps += chunk;
    radii_and_centres(c, rr);
  }
  pack.box = box / mean;
  pack.mean_diameter_m = mean;
  pack.centre.resize(n);
  pack.diameter.resize(n);
  double solid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p = c[i];
    for (int a = 0; a < 3; ++a) p[a] -= box * std::floor(p[a] / box);
    pack.centre[i] = p / mean;
    pack.diameter[i] = 2 * rr[i] / mean;
    solid += std::numbers::pi / 6 * std::pow(pack.diameter[i], 3);
  }
  pack.porosity = 1 - solid / std::pow(pack.box, 3);
  return pack;
}

}  // namespace softsand::coupling
