#include "coupling/fracture_pattern.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"

namespace softsand::coupling {

namespace {

// The 8 neighbours in circular order (N, NE, E, SE, S, SW, W, NW), as (di, dj).
constexpr std::array<std::array<int, 2>, 8> ring8{{{0, 1}, {1, 1}, {1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}}};

struct Image {
  int nx, ny;
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny; }
  Index at(int i, int j) const { return Index(i) + Index(nx) * j; }
};

// Values of the 8 neighbours of (i, j) in ring8 order (0 outside the image).
std::array<int, 8> neighbours(const Mask& m, const Image& im, int i, int j) {
  std::array<int, 8> p{};
  for (int k = 0; k < 8; ++k) {
    const int a = i + ring8[k][0], b = j + ring8[k][1];
    p[k] = im.inside(a, b) && m[im.at(a, b)] ? 1 : 0;
  }
  return p;
}

int count(const std::array<int, 8>& p) {
  int s = 0;
  for (int v : p) s += v;
  return s;
}

// 0 -> 1 transitions around the neighbourhood (Zhang-Suen's A(P1)).
int transitions(const std::array<int, 8>& p) {
  int t = 0;
  for (int k = 0; k < 8; ++k) t += (p[k] == 0 && p[(k + 1) % 8] == 1) ? 1 : 0;
  return t;
}

// Yokoi's 8-connectivity number: the number of 8-connected pieces that the neighbours of a
// cell would fall into without it (ring order with edge neighbours at even k). A cell with
// number 1 joins nothing that would not stay joined: it is "simple" and can go.
int connectivity_number(const std::array<int, 8>& p) {
  int t = 0;
  for (int k = 0; k < 8; k += 2) {
    const int a = 1 - p[k], b = 1 - p[k + 1], c = 1 - p[(k + 2) % 8];
    t += a - a * b * c;
  }
  return t;
}

// 8-connected components of the cells with keep[n] set; label -1 elsewhere. Serial scan in
// index order, so the labels are deterministic.
int label_components(const std::vector<std::uint8_t>& keep, const Image& im, std::vector<int>& label) {
  label.assign(keep.size(), -1);
  std::vector<Index> stack;
  int next = 0;
  for (int j = 0; j < im.ny; ++j)
    for (int i = 0; i < im.nx; ++i) {
      if (!keep[im.at(i, j)] || label[im.at(i, j)] >= 0) continue;
      label[im.at(i, j)] = next;
      stack.assign(1, im.at(i, j));
      while (!stack.empty()) {
        const Index n = stack.back();
        stack.pop_back();
        const int ci = int(n % im.nx), cj = int(n / im.nx);
        for (const auto& d : ring8) {
          const int a = ci + d[0], b = cj + d[1];
          if (!im.inside(a, b)) continue;
          const Index q = im.at(a, b);
          if (keep[q] && label[q] < 0) {
            label[q] = next;
            stack.push_back(q);
          }
        }
      }
      ++next;
    }
  return next;
}

// The skeleton taken apart: junction cells, their zone (junctions and the skeleton cells
// next to them), and the pieces of skeleton between zones.
struct SkeletonGraph {
  std::vector<std::uint8_t> junction, zone;
  std::vector<int> piece;       // piece label of each non-zone skeleton cell, -1 elsewhere
  std::vector<int> cells;       // cells of each piece
  std::vector<int> tips;        // cells of each piece with exactly one skeleton neighbour
  std::vector<int> touches;     // does the piece border a zone (0/1)
  std::vector<std::uint8_t> is_tip;
};

SkeletonGraph analyse(const Mask& s, const Image& im) {
  SkeletonGraph g;
  const Index n = Index(im.nx) * im.ny;
  g.junction.assign(n, 0);
  g.zone.assign(n, 0);
  g.is_tip.assign(n, 0);
  for (int j = 0; j < im.ny; ++j)
    for (int i = 0; i < im.nx; ++i) {
      if (!s[im.at(i, j)]) continue;
      const auto p = neighbours(s, im, i, j);
      if (count(p) >= 3) g.junction[im.at(i, j)] = 1;
      if (count(p) == 1) g.is_tip[im.at(i, j)] = 1;
    }
  for (int j = 0; j < im.ny; ++j)
    for (int i = 0; i < im.nx; ++i) {
      if (!g.junction[im.at(i, j)]) continue;
      g.zone[im.at(i, j)] = 1;
      for (const auto& d : ring8) {
        const int a = i + d[0], b = j + d[1];
        if (im.inside(a, b) && s[im.at(a, b)]) g.zone[im.at(a, b)] = 1;
      }
    }
  std::vector<std::uint8_t> free(n, 0);
  for (Index q = 0; q < n; ++q) free[q] = s[q] && !g.zone[q];
  const int pieces = label_components(free, im, g.piece);
  g.cells.assign(pieces, 0);
  g.tips.assign(pieces, 0);
  g.touches.assign(pieces, 0);
  for (int j = 0; j < im.ny; ++j)
    for (int i = 0; i < im.nx; ++i) {
      const int c = g.piece[im.at(i, j)];
      if (c < 0) continue;
      ++g.cells[c];
      g.tips[c] += g.is_tip[im.at(i, j)];
      for (const auto& d : ring8) {
        const int a = i + d[0], b = j + d[1];
        if (im.inside(a, b) && g.zone[im.at(a, b)]) g.touches[c] = 1;
      }
    }
  return g;
}

// Removes spurs (short pieces between a tip and a zone) and one-cell tips left in a zone.
// Returns whether anything was removed.
bool remove_spurs(Mask& s, const Image& im, const SkeletonGraph& g, int min_cells) {
  std::vector<std::uint8_t> spur(g.cells.size(), 0);
  bool any = false;
  for (std::size_t c = 0; c < g.cells.size(); ++c)
    if (g.tips[c] >= 1 && g.touches[c] && g.cells[c] < min_cells) spur[c] = 1, any = true;
  Mask out = s;
  for (int j = 0; j < im.ny; ++j)
    for (int i = 0; i < im.nx; ++i) {
      const Index q = im.at(i, j);
      if (!s[q]) continue;
      if (g.piece[q] >= 0 && spur[g.piece[q]]) {
        out[q] = 0;
        continue;
      }
      if (!g.zone[q] || g.junction[q]) continue;
      // A zone cell that is a tip, or that only joins a spur to its junction, goes too.
      bool next_to_spur = false, next_to_kept = false;
      for (const auto& d : ring8) {
        const int a = i + d[0], b = j + d[1];
        if (!im.inside(a, b)) continue;
        const int c = g.piece[im.at(a, b)];
        if (c < 0) continue;
        (spur[c] ? next_to_spur : next_to_kept) = true;
      }
      if (g.is_tip[q] || (next_to_spur && !next_to_kept)) {
        out[q] = 0;
        any = true;
      }
    }
  if (any) s.swap(out);
  return any;
}

double box_counting_dimension(const Mask& m, const Image& im) {
  int i0 = im.nx, i1 = -1, j0 = im.ny, j1 = -1;
  for (int j = 0; j < im.ny; ++j)
    for (int i = 0; i < im.nx; ++i)
      if (m[im.at(i, j)]) i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
  if (i1 < 0) return 0;
  const int extent = std::max(i1 - i0 + 1, j1 - j0 + 1);
  std::vector<double> ls, ln;
  for (int s = 1; 4 * s <= extent; s *= 2) {
    const int bx = (i1 - i0) / s + 1, by = (j1 - j0) / s + 1;
    std::vector<std::uint8_t> hit(std::size_t(bx) * by, 0);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (m[im.at(i, j)]) hit[std::size_t((i - i0) / s) + std::size_t(bx) * ((j - j0) / s)] = 1;
    ls.push_back(std::log(double(s)));
    ln.push_back(std::log(double(std::count(hit.begin(), hit.end(), std::uint8_t{1}))));
  }
  if (ls.size() < 3) return 0;  // too small a region for a slope
  const double k = double(ls.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t q = 0; q < ls.size(); ++q) sx += ls[q], sy += ln[q], sxx += ls[q] * ls[q], sxy += ls[q] * ln[q];
  return -(k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace

Mask opened_region(const FractureSlice& before, const FractureSlice& after, int centre_i, int centre_j,
                   int min_piece) {
  if (before.nx != after.nx || before.ny != after.ny || before.cls.size() != after.cls.size() ||
      after.cls.size() != std::size_t(after.nx) * std::size_t(after.ny))
    throw InputError("fracture pattern: the slices before and after injection are of different grids");
  const Image im{after.nx, after.ny};
  const std::size_t n = after.cls.size();
  auto open = [](const FractureSlice& sl, std::size_t q) { return sl.cls[q] == CellClass::open_fluid; };
  // The borehole: the open cluster of the slice before injection that holds the centre.
  std::vector<std::uint8_t> was_open(n, 0);
  for (std::size_t q = 0; q < n; ++q) was_open[q] = open(before, q);
  std::vector<int> before_label;
  label_components(was_open, im, before_label);
  const int hole = im.inside(centre_i, centre_j) ? before_label[im.at(centre_i, centre_j)] : -1;
  // What opened (open now, not before) and what is left of the borehole, joined.
  std::vector<std::uint8_t> grown(n, 0), is_new(n, 0);
  for (std::size_t q = 0; q < n; ++q) is_new[q] = open(after, q) && !was_open[q];
  // Opened pieces of min_piece cells or fewer are the jitter of grains at the pore walls.
  std::vector<int> new_label;
  const int pieces = label_components(is_new, im, new_label);
  std::vector<int> piece_cells(pieces, 0);
  for (std::size_t q = 0; q < n; ++q)
    if (new_label[q] >= 0) ++piece_cells[new_label[q]];
  for (std::size_t q = 0; q < n; ++q) {
    is_new[q] = is_new[q] && piece_cells[new_label[q]] > min_piece;
    grown[q] = is_new[q] || (hole >= 0 && before_label[q] == hole && open(after, q));
  }
  std::vector<int> label;
  const int k = label_components(grown, im, label);
  std::vector<std::uint8_t> has_new(k, 0), has_hole(k, 0);
  for (std::size_t q = 0; q < n; ++q) {
    if (label[q] < 0) continue;
    if (is_new[q]) has_new[label[q]] = 1;
    if (hole >= 0 && before_label[q] == hole) has_hole[label[q]] = 1;
  }
  // Without a borehole at the centre every opened piece counts; with one, those grown from it.
  Mask region(n, 0);
  for (std::size_t q = 0; q < n; ++q)
    region[q] = label[q] >= 0 && has_new[label[q]] && (hole < 0 || has_hole[label[q]]);
  return region;
}

Mask skeleton(const Mask& m, int nx, int ny) {
  const Image im{nx, ny};
  Mask s = m;
  std::vector<Index> drop;
  // Zhang & Suen (1984): two sub-iterations, each deleting boundary cells that are neither
  // line ends (2..6 neighbours) nor bridges (one 0 -> 1 crossing), south-east then
  // north-west ones first; until nothing changes.
  for (bool changed = true; changed;) {
    changed = false;
    for (int pass = 0; pass < 2; ++pass) {
      drop.clear();
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          if (!s[im.at(i, j)]) continue;
          const auto p = neighbours(s, im, i, j);  // N NE E SE S SW W NW
          const int b = count(p);
          if (b < 2 || b > 6 || transitions(p) != 1) continue;
          const int n = p[0], e = p[2], so = p[4], w = p[6];
          const bool ok = pass == 0 ? (n * e * so == 0 && e * so * w == 0) : (n * e * w == 0 && n * so * w == 0);
          if (ok) drop.push_back(im.at(i, j));
        }
      for (Index q : drop) s[q] = 0;
      changed = changed || !drop.empty();
    }
  }
  // Zhang-Suen leaves staircases two cells thick on diagonals, where a cell of a plain line
  // has three neighbours and would read as a junction. Delete, one at a time in index order,
  // every simple cell that is not a line end (two or more neighbours, among them two that
  // touch each other); what remains has three or more neighbours only where lines meet.
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!s[im.at(i, j)]) continue;
        const auto p = neighbours(s, im, i, j);
        if (count(p) >= 2 && connectivity_number(p) == 1) {
          s[im.at(i, j)] = 0;
          changed = true;
        }
      }
  }
  return s;
}

FracturePattern measure_pattern(const Mask& region, int nx, int ny, const PatternFrame& f) {
  if (nx <= 0 || ny <= 0 || region.size() != std::size_t(nx) * std::size_t(ny))
    throw InputError("fracture pattern: the mask has " + std::to_string(region.size()) + " cells, not " +
                     std::to_string(nx) + " x " + std::to_string(ny));
  if (!(f.cell_radius > 0) || !(f.inlet_radius >= 0) || !std::isfinite(f.centre_i) || !std::isfinite(f.centre_j) ||
      f.min_branch_cells < 1)
    throw InputError("fracture pattern: the frame needs a finite centre, inlet radius >= 0, cell radius > 0 and "
                     "min_branch_cells >= 1");
  const Image im{nx, ny};
  FracturePattern out;
  std::array<std::uint8_t, 360> sector{};
  double reach = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!region[im.at(i, j)]) continue;
      ++out.region_cells;
      const double dx = i - f.centre_i, dy = j - f.centre_j, r = std::hypot(dx, dy);
      reach = std::max(reach, r);
      if (r > f.inlet_radius + f.min_branch_cells && r > 0) {
        const double deg = std::atan2(dy, dx) * 180.0 / std::numbers::pi;
        const double half = 0.5 / r * 180.0 / std::numbers::pi;  // half the cell's angular width
        for (int k = int(std::floor(deg - half)); k <= int(std::floor(deg + half)); ++k) sector[((k % 360) + 360) % 360] = 1;
      }
    }
  if (out.region_cells == 0) return out;
  out.radial_reach = reach / f.cell_radius;
  out.angular_coverage = double(std::count(sector.begin(), sector.end(), std::uint8_t{1})) / 360.0;
  out.dimension = box_counting_dimension(region, im);

  Mask s = skeleton(region, nx, ny);
  for (int it = 0; it < 50; ++it)
    if (!remove_spurs(s, im, analyse(s, im), f.min_branch_cells)) break;
  const SkeletonGraph g = analyse(s, im);
  // Short pieces between two zones are links inside one junction, not branches.
  std::vector<std::uint8_t> link(g.cells.size(), 0), nodes(s.size(), 0);
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    link[c] = g.touches[c] && g.tips[c] == 0 && g.cells[c] < f.min_branch_cells;
    if (link[c]) continue;
    ++out.branches;
    // A small isolated piece is what a disc thins to: one branch without tips.
    if (g.touches[c] || g.cells[c] >= f.min_branch_cells) out.tips += g.tips[c];
  }
  for (std::size_t q = 0; q < s.size(); ++q) nodes[q] = g.zone[q] || (g.piece[q] >= 0 && link[g.piece[q]]);
  std::vector<int> label;
  out.junctions = label_components(nodes, im, label);
  if (out.branches == 0 && std::find(s.begin(), s.end(), std::uint8_t{1}) != s.end()) out.branches = 1;
  return out;
}

Index grains_displaced(std::span<const Vec3> x0, std::span<const Vec3> x, std::span<const double> d) {
  if (x0.size() != x.size() || x.size() != d.size())
    throw InputError("grains_displaced: positions and diameters of different lengths");
  Index k = 0;
  for (std::size_t q = 0; q < x.size(); ++q) k += (x[q] - x0[q]).norm() > d[q] ? 1 : 0;
  return k;
}

}  // namespace softsand::coupling
