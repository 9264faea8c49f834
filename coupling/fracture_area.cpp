#include "coupling/fracture_area.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/parallel.hpp"

namespace softsand::coupling {

namespace {

void check_grid(const FractureGrid& g) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(g.lo[a]) || !std::isfinite(g.hi[a]) || !(g.hi[a] > g.lo[a]))
      throw InputError("fracture grid: hi must be above lo on every axis (axis " + std::to_string(a) + ")");
    if (g.n[a] < 1) throw InputError("fracture grid: at least one cell per axis");
  }
  if (g.slice < 0 || g.slice >= g.n[2])
    throw InputError("fracture grid: slice " + std::to_string(g.slice) + " is outside 0.." +
                     std::to_string(g.n[2] - 1));
  if (!std::isfinite(g.fluid_below)) throw InputError("fracture grid: fluid_below must be finite");
  if (g.min_cluster < 0) throw InputError("fracture grid: min_cluster must be >= 0");
  if (g.samples < 1) throw InputError("fracture grid: samples must be >= 1");
}

// Squared SI distance from cell coordinate c to the cell [a, a + 1] (cell size d): nearest
// point and farther end. Same arithmetic as solid_fraction.cpp, scaled by d.
inline void interval_dist2(double c, int a, double d, double& near2, double& far2) {
  const double lo = d * (a - c), hi = d * (a + 1 - c);
  const double dn = lo > 0 ? lo : (hi < 0 ? -hi : 0.0);
  const double df = std::max(std::abs(lo), std::abs(hi));
  near2 = dn * dn;
  far2 = df * df;
}

// First and last cell (clipped to [0, n)) touched by [c - w, c + w] in cell coordinates;
// first > last when none is. Clamped in double so far-away grains cannot overflow int.
inline void cell_range(double c, double w, int n, int& first, int& last) {
  first = int(std::clamp(std::floor(c - w), -1.0, double(n)));
  last = int(std::clamp(std::floor(c + w), -1.0, double(n)));
  first = std::max(first, 0);
  last = std::min(last, n - 1);
}

// A sphere that reaches the slice, in cell coordinates, with its z part precomputed.
struct Disc {
  double px, py, pz, r2;  // centre (cells), radius^2 (m^2)
  double nz2, fz2;        // squared distance to the slice slab: nearest, farthest (m^2)
  int i0, i1;             // columns it reaches
};

}  // namespace

std::vector<double> slice_coverage(const FractureGrid& g, std::span<const Vec3> x, std::span<const double> r) {
  check_grid(g);
  if (x.size() != r.size())
    throw InputError("fracture grid: " + std::to_string(x.size()) + " centres but " + std::to_string(r.size()) +
                     " radii");
  const int nx = g.n[0], ny = g.n[1], k = g.slice;
  const Vec3 d = (g.hi - g.lo).cwiseQuotient(Vec3(g.n[0], g.n[1], g.n[2]));

  // Spheres reaching the slice, and for each row the spheres reaching it in index order
  // (counting sort), so that each row sums in a fixed order.
  std::vector<Disc> discs;
  std::vector<int> j0s, j1s;
  for (std::size_t s = 0; s < x.size(); ++s) {
    if (!x[s].allFinite() || !std::isfinite(r[s]) || !(r[s] > 0))
      throw InputError("fracture grid: sphere " + std::to_string(s) + " has a non-finite centre or a radius <= 0");
    Disc c;
    c.px = (x[s][0] - g.lo[0]) / d[0];
    c.py = (x[s][1] - g.lo[1]) / d[1];
    c.pz = (x[s][2] - g.lo[2]) / d[2];
    c.r2 = r[s] * r[s];
    interval_dist2(c.pz, k, d[2], c.nz2, c.fz2);
    if (c.nz2 >= c.r2) continue;
    int j0, j1;
    cell_range(c.px, r[s] / d[0], nx, c.i0, c.i1);
    cell_range(c.py, r[s] / d[1], ny, j0, j1);
    if (c.i0 > c.i1 || j0 > j1) continue;
    discs.push_back(c);
    j0s.push_back(j0);
    j1s.push_back(j1);
  }
  std::vector<std::size_t> start(std::size_t(ny) + 1, 0);
  for (std::size_t s = 0; s < discs.size(); ++s)
    for (int j = j0s[s]; j <= j1s[s]; ++j) ++start[std::size_t(j) + 1];
  for (int j = 0; j < ny; ++j) start[std::size_t(j) + 1] += start[std::size_t(j)];
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  std::vector<std::size_t> entries(start.back());
  for (std::size_t s = 0; s < discs.size(); ++s)
    for (int j = j0s[s]; j <= j1s[s]; ++j) entries[fill[std::size_t(j)]++] = s;

  std::vector<double> cov(std::size_t(nx) * std::size_t(ny), 0.0);
  const int ns = g.samples;
  const double inv = 1.0 / ns, wgt = 1.0 / (double(ns) * ns * ns);
  parallel_for(
      std::size_t(ny),
      [&](std::size_t jr) {
        const int j = int(jr);
        std::vector<double> sx(static_cast<std::size_t>(ns)), sy(sx), sz(sx);
        double* row = cov.data() + std::size_t(nx) * jr;
        for (std::size_t e = start[jr]; e < start[jr + 1]; ++e) {
          const Disc& c = discs[entries[e]];
          double ny2, fy2;
          interval_dist2(c.py, j, d[1], ny2, fy2);
          if (c.nz2 + ny2 >= c.r2) continue;
          for (int t = 0; t < ns; ++t) {
            const double oy = d[1] * (j + (t + 0.5) * inv - c.py), oz = d[2] * (k + (t + 0.5) * inv - c.pz);
            sy[std::size_t(t)] = oy * oy;
            sz[std::size_t(t)] = oz * oz;
          }
          for (int i = c.i0; i <= c.i1; ++i) {
            double nx2, fx2;
            interval_dist2(c.px, i, d[0], nx2, fx2);
            if (nx2 + ny2 + c.nz2 >= c.r2) continue;
            double eps = 1.0;
            if (fx2 + fy2 + c.fz2 > c.r2) {  // cut cell: count the sub-points inside
              for (int t = 0; t < ns; ++t) {
                const double ox = d[0] * (i + (t + 0.5) * inv - c.px);
                sx[std::size_t(t)] = ox * ox;
              }
              int count = 0;
              for (int zc = 0; zc < ns; ++zc)
                for (int yb = 0; yb < ns; ++yb) {
                  const double lim = c.r2 - sz[std::size_t(zc)] - sy[std::size_t(yb)];
                  if (lim <= 0) continue;
                  for (int xa = 0; xa < ns; ++xa) count += sx[std::size_t(xa)] < lim;
                }
              if (count == 0) continue;
              eps = count * wgt;
            }
            row[i] += eps;
          }
        }
        for (int i = 0; i < nx; ++i) row[i] = std::min(1.0, row[i]);
      },
      8);
  return cov;
}

FractureSlice classify_slice(const FractureGrid& g, std::vector<double> coverage) {
  check_grid(g);
  const int nx = g.n[0], ny = g.n[1];
  const std::size_t n = std::size_t(nx) * std::size_t(ny);
  if (coverage.size() != n)
    throw InputError("fracture grid: coverage image has " + std::to_string(coverage.size()) + " cells, the grid " +
                     std::to_string(n));
  for (double c : coverage)
    if (!std::isfinite(c)) throw InputError("fracture grid: non-finite coverage");

  FractureSlice out;
  out.nx = nx;
  out.ny = ny;
  out.cell_area = (g.hi[0] - g.lo[0]) / nx * ((g.hi[1] - g.lo[1]) / ny);
  out.cls.assign(n, CellClass::grain);

  // Flood fill from each unlabelled fluid cell in scan order: labels and sizes depend on
  // the image only.
  std::vector<int> label(n, -1);
  std::vector<Index> size;
  std::vector<std::size_t> stack;
  const int nb = g.connectivity == Connectivity::four ? 4 : 8;
  const int di[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  auto is_fluid = [&](std::size_t c) { return coverage[c] < g.fluid_below; };
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (!is_fluid(seed) || label[seed] >= 0) continue;
    const int id = int(size.size());
    Index count = 0;
    label[seed] = id;
    stack.push_back(seed);
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      ++count;
      const int i = int(c % std::size_t(nx)), j = int(c / std::size_t(nx));
      for (int q = 0; q < nb; ++q) {
        const int a = i + di[q], b = j + dj[q];
        if (a < 0 || a >= nx || b < 0 || b >= ny) continue;
        const std::size_t m = std::size_t(a) + std::size_t(nx) * std::size_t(b);
        if (label[m] >= 0 || !is_fluid(m)) continue;
        label[m] = id;
        stack.push_back(m);
      }
    }
    size.push_back(count);
    if (count > g.min_cluster) {
      ++out.clusters;
      out.open_cells += count;
      out.largest_cluster = std::max(out.largest_cluster, count);
    }
  }
  for (std::size_t c = 0; c < n; ++c)
    if (label[c] >= 0)
      out.cls[c] = size[std::size_t(label[c])] > g.min_cluster ? CellClass::open_fluid : CellClass::fluid;
  out.coverage = std::move(coverage);
  return out;
}

FractureSlice measure_slice(const FractureGrid& g, std::span<const Vec3> x, std::span<const double> r) {
  return classify_slice(g, slice_coverage(g, x, r));
}

namespace {

void check_same_grid(const FractureSlice& a, const FractureSlice& b) {
  const std::size_t n = std::size_t(a.nx) * std::size_t(a.ny);
  if (a.nx != b.nx || a.ny != b.ny || a.cls.size() != n || b.cls.size() != n ||
      !(std::abs(a.cell_area - b.cell_area) <= 1e-12 * std::abs(a.cell_area)))
    throw InputError("fracture area: the slices before and after injection are not of the same grid (" +
                     std::to_string(a.nx) + " x " + std::to_string(a.ny) + " against " + std::to_string(b.nx) + " x " +
                     std::to_string(b.ny) + ")");
}

}  // namespace

FractureArea fracture_area(const FractureSlice& before, const FractureSlice& after) {
  check_same_grid(before, after);
  FractureArea fa;
  fa.cells = after.open_cells - before.open_cells;
  fa.m2 = double(fa.cells) * after.cell_area;
  for (std::size_t c = 0; c < after.cls.size(); ++c)
    fa.new_open_cells += after.cls[c] == CellClass::open_fluid && before.cls[c] != CellClass::open_fluid;
  fa.clusters_before = before.clusters;
  fa.clusters_after = after.clusters;
  fa.largest_after = after.largest_cluster;
  return fa;
}

void write_fracture_png(const std::filesystem::path& path, const FractureSlice& after, const FractureSlice* before,
                        int scale) {
  const std::size_t n = std::size_t(std::max(after.nx, 0)) * std::size_t(std::max(after.ny, 0));
  if (after.nx < 1 || after.ny < 1 || after.cls.size() != n || after.coverage.size() != n)
    throw InputError("fracture png: the slice is empty or its images do not match nx x ny");
  if (before) check_same_grid(*before, after);
  auto known = [](CellClass k) { return std::uint8_t(k) <= std::uint8_t(CellClass::open_fluid); };
  for (std::size_t c = 0; c < n; ++c)
    if (!std::isfinite(after.coverage[c]) || !known(after.cls[c]) || (before && !known(before->cls[c])))
      throw InputError("fracture png: non-finite coverage or an unknown cell class at cell " + std::to_string(c) +
                       "; nothing written to " + path.string());
  if (scale < 1 || scale > 64 || double(n) * scale * scale > 1e9)
    throw InputError("fracture png: scale must be 1..64 and the image below 1e9 pixels");
  const std::filesystem::path parent = path.parent_path().empty() ? "." : path.parent_path();
  if (!std::filesystem::is_directory(parent)) throw IoError("cannot write " + path.string() + ": no such folder");

  static const unsigned char colour[3][3] = {{140, 105, 60}, {170, 210, 245}, {215, 30, 30}};  // grain, fluid, fracture
  const int w = after.nx * scale, h = after.ny * scale;
  vtkNew<vtkImageData> image;
  image->SetDimensions(w, h, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* px = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t c = std::size_t(x / scale) + std::size_t(after.nx) * std::size_t(y / scale);
      int k = after.cls[c] == CellClass::grain ? 0 : 1;
      if (after.cls[c] == CellClass::open_fluid && !(before && before->cls[c] == CellClass::open_fluid)) k = 2;
      unsigned char* p = px + 3 * (std::size_t(x) + std::size_t(w) * std::size_t(y));
      std::copy(colour[k], colour[k] + 3, p);
    }

  const std::filesystem::path tmp = temporary_name(path);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(image);
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(tmp, ec)) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot write " + path.string() + " (disk full or not writable?)");
  }
  commit_file(tmp, path);
}

}  // namespace softsand::coupling
