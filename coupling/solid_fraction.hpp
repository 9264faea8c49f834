#pragma once
// Solid fraction of lattice cells covered by a sphere, and the PSM weighting B.
//
// Lattice coordinates: cell (i, j, k) covers [i, i+1) x [j, j+1) x [k, k+1) (cell units);
// an SI point x maps to (x - origin) / dx. Cells entirely inside the sphere (farthest
// corner within R) get eps = 1, cells entirely outside (nearest point beyond R) are
// skipped, the cut cells are sampled on a regular n x n x n sub-grid (midpoints; the test
// of a sub-point is three table look-ups and two adds). The summed volume of a sphere is
// then the sub-lattice point count of the sphere at spacing dx/n: at 6 cells per diameter
// and n = 6 the error is 0.2% (worst of 50 random centres, tests/coupling), far
// inside the 1% asked for; n = 4 gives 0.6%.
#include <array>
#include <cstdint>
#include <vector>

#include "core/types.hpp"

namespace softsand::coupling {

// Which PSM weighting: Noble & Torczynski (1998) B = eps (tau - 1/2) / ((1 - eps) + (tau - 1/2))
// (keeps the solid boundary at the same place for any tau), or the simpler B = eps.
enum class Weighting { noble_torczynski, solid_fraction };
const char* to_string(Weighting w);

inline double psm_weight(double eps, double tau, Weighting w) {
  if (w == Weighting::solid_fraction) return eps;
  const double t = tau - 0.5;
  return eps * t / ((1.0 - eps) + t);
}

// One covered cell of one sphere: interior cell coordinates (wrapped on periodic axes) and
// the offset r of the cell centre from the sphere centre (cell units, unwrapped).
struct CellCover {
  std::array<int, 3> ijk;
  double eps;
  double rx, ry, rz;
};

struct GridShape {
  std::array<int, 3> n{0, 0, 0};                  // interior cells per axis
  std::array<bool, 3> periodic{true, true, true};  // wrap cell indices on this axis
};

// Appends the cells covered by a sphere of centre p and radius r (cell units) to out, in
// (k, j, i) order; cells outside a non-periodic grid are dropped. samples = n >= 1.
void sphere_cover(const std::array<double, 3>& p, double r, const GridShape& grid, int samples,
                  std::vector<CellCover>& out);

}  // namespace softsand::coupling
