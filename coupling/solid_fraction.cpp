#include "coupling/solid_fraction.hpp"

#include <algorithm>
#include <cmath>

namespace softsand::coupling {

const char* to_string(Weighting w) {
  return w == Weighting::noble_torczynski ? "noble_torczynski" : "solid_fraction";
}

namespace {

// Squared distance from x to the interval [a, a + 1] (nearest) and to its farther end.
inline void interval_dist2(double x, int a, double& near2, double& far2) {
  const double lo = a - x, hi = a + 1 - x;
  const double dn = lo > 0 ? lo : (hi < 0 ? -hi : 0.0);
  const double df = std::max(std::abs(lo), std::abs(hi));
  near2 = dn * dn;
  far2 = df * df;
}

// Sub-points (a, b, c) of a cut cell with sx[a] + sy[b] + sz[c] < r2, tested as
// sx[a] < r2 - sz[c] - sy[b]; the fixed-size form (the default 6 samples) vectorises.
inline int count_inside(int ns, const double* sx, const double* sy, const double* sz, double r2) {
  int count = 0;
  for (int c = 0; c < ns; ++c)
    for (int b = 0; b < ns; ++b) {
      const double lim = r2 - sz[c] - sy[b];
      for (int a = 0; a < ns; ++a) count += sx[a] < lim;
    }
  return count;
}
template <int N>
inline int count_inside(const double* sx, const double* sy, const double* sz, double r2) {
  return count_inside(N, sx, sy, sz, r2);
}

inline int wrap(int i, int n) {
  int m = i % n;
  return m < 0 ? m + n : m;
}

}  // namespace

void sphere_cover(const std::array<double, 3>& p, double r, const GridShape& grid, int samples,
                  std::vector<CellCover>& out) {
  const int ns = std::max(1, samples);
  const double r2 = r * r;
  const double inv = 1.0 / ns, wgt = 1.0 / (double(ns) * ns * ns);
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = int(std::floor(p[a] - r));
    hi[a] = int(std::floor(p[a] + r));
  }
  std::vector<double> sx(ns), sy(ns), sz(ns);
  for (int k = lo[2]; k <= hi[2]; ++k) {
    if (!grid.periodic[2] && (k < 0 || k >= grid.n[2])) continue;
    double nz, fz;
    interval_dist2(p[2], k, nz, fz);
    if (nz >= r2) continue;
    for (int j = lo[1]; j <= hi[1]; ++j) {
      if (!grid.periodic[1] && (j < 0 || j >= grid.n[1])) continue;
      double ny, fy;
      interval_dist2(p[1], j, ny, fy);
      if (nz + ny >= r2) continue;
      for (int i = lo[0]; i <= hi[0]; ++i) {
        if (!grid.periodic[0] && (i < 0 || i >= grid.n[0])) continue;
        double nx, fx;
        interval_dist2(p[0], i, nx, fx);
        if (nx + ny + nz >= r2) continue;
        double eps = 1.0;
        if (fx + fy + fz > r2) {
          for (int s = 0; s < ns; ++s) {
            const double ox = i + (s + 0.5) * inv - p[0], oy = j + (s + 0.5) * inv - p[1],
                         oz = k + (s + 0.5) * inv - p[2];
            sx[s] = ox * ox;
            sy[s] = oy * oy;
            sz[s] = oz * oz;
          }
          // Every sub-point tested, without branches: the earlier walk in from both ends of
          // each x line tested fewer points but mispredicted its exits (perf: 38% of a
          // heleshaw_paper step in this function). The same counts, 2.5x faster: 31 ->
          // 12.4 us per grain of that case.
          const int count = ns == 6 ? count_inside<6>(sx.data(), sy.data(), sz.data(), r2)
                                    : count_inside(ns, sx.data(), sy.data(), sz.data(), r2);
          if (count == 0) continue;
          eps = count * wgt;
        }
        out.push_back({{grid.periodic[0] ? wrap(i, grid.n[0]) : i, grid.periodic[1] ? wrap(j, grid.n[1]) : j,
                        grid.periodic[2] ? wrap(k, grid.n[2]) : k},
                       eps,
                       i + 0.5 - p[0],
                       j + 0.5 - p[1],
                       k + 0.5 - p[2]});
      }
    }
  }
}

}  // namespace softsand::coupling
