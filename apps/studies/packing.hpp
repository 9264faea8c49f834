#pragma once
// Fixed test packings for the bench and the permeability check (no DEM preparation).
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/types.hpp"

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

}  // namespace softsand::coupling
