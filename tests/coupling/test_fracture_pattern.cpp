// Fracture pattern measures (coupling/fracture_pattern.hpp) on synthetic patterns with known
// answers: a disc, crosses of N arms, a branching tree, a ring, a line.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "coupling/fracture_pattern.hpp"

using namespace softsand;
using namespace softsand::coupling;

namespace {

constexpr int N = 400;
constexpr double C = 200;  // centre cell

struct Canvas {
  Mask m = Mask(std::size_t(N) * N, 0);
  void set(int i, int j) {
    if (i >= 0 && j >= 0 && i < N && j < N) m[std::size_t(i) + std::size_t(N) * j] = 1;
  }
  void disc(double ci, double cj, double r) {
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i)
        if (std::hypot(i - ci, j - cj) <= r) set(i, j);
  }
  void ring(double r0, double r1) {
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        const double r = std::hypot(i - C, j - C);
        if (r >= r0 && r <= r1) set(i, j);
      }
  }
  // A thick segment: cells within half_width of the segment (a, b).
  void segment(double ai, double aj, double bi, double bj, double half_width) {
    const double li = bi - ai, lj = bj - aj, l2 = li * li + lj * lj;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        const double t = std::clamp(((i - ai) * li + (j - aj) * lj) / l2, 0.0, 1.0);
        if (std::hypot(i - ai - t * li, j - aj - t * lj) <= half_width) set(i, j);
      }
  }
};

PatternFrame frame(double inlet = 10) {
  PatternFrame f;
  f.centre_i = C;
  f.centre_j = C;
  f.inlet_radius = inlet;
  f.cell_radius = 190;
  f.min_branch_cells = 8;
  return f;
}

}  // namespace

TEST_CASE("fracture pattern - a disc: one branch, no tips, full coverage, dimension 2") {
  Canvas c;
  c.disc(C, C, 60);
  const FracturePattern p = measure_pattern(c.m, N, N, frame());
  CHECK(p.tips == 0);
  CHECK(p.branches == 1);
  CHECK(p.angular_coverage == doctest::Approx(1.0));
  CHECK(p.radial_reach == doctest::Approx(60.0 / 190).epsilon(0.02));
  CHECK(p.dimension == doctest::Approx(2.0).epsilon(0.08));
}

TEST_CASE("fracture pattern - a star of N thick arms: N branches, N tips, one junction") {
  for (int arms : {2, 3, 4, 6})
  for (double turn : {0.0, 0.3, 0.7}) {  // rasterised at several angles
    CAPTURE(arms);
    CAPTURE(turn);
    Canvas c;
    c.disc(C, C, 12);  // the borehole the arms grow from
    for (int k = 0; k < arms; ++k) {
      const double a = 2 * std::numbers::pi * k / arms + turn;
      c.segment(C, C, C + 170 * std::cos(a), C + 170 * std::sin(a), 3);
    }
    const FracturePattern p = measure_pattern(c.m, N, N, frame(12));
    CHECK(p.tips == arms);
    if (arms == 2) {
      CHECK(p.branches == 1);  // a straight line through the borehole has no junction
    } else {
      CHECK(p.branches == arms);
      CHECK(p.junctions == 1);
    }
    CHECK(p.radial_reach == doctest::Approx(173.0 / 190).epsilon(0.02));
    // Each arm (7 cells wide) spans about 2 atan(3.5 / 24) = 17 degrees at twice the inlet radius.
    CHECK(p.angular_coverage > 0.03 * arms);
    CHECK(p.angular_coverage < 0.06 * arms);
    CHECK(p.dimension < 1.5);
  }
}

TEST_CASE("fracture pattern - a branching tree: 7 branches, 5 tips, 3 junctions") {
  for (double hw : {1.5, 2.5, 3.5}) {
  CAPTURE(hw);
  Canvas c;
  c.segment(30, 200, 150, 200, hw);   // trunk
  c.segment(150, 200, 250, 110, hw);  // first split
  c.segment(150, 200, 250, 290, hw);
  c.segment(250, 110, 370, 60, hw);   // second splits
  c.segment(250, 110, 370, 150, hw);
  c.segment(250, 290, 370, 250, hw);
  c.segment(250, 290, 370, 340, hw);
  const FracturePattern p = measure_pattern(c.m, N, N, frame());
  CHECK(p.tips == 5);
  CHECK(p.branches == 7);
  CHECK(p.junctions == 3);
  }
}

TEST_CASE("fracture pattern - a ring (a widened borehole): one branch, no tips") {
  Canvas c;
  c.ring(40, 52);
  const FracturePattern p = measure_pattern(c.m, N, N, frame());
  CHECK(p.tips == 0);
  CHECK(p.branches == 1);
  CHECK(p.junctions == 0);
  CHECK(p.angular_coverage == doctest::Approx(1.0));
}

TEST_CASE("fracture pattern - a thin line has dimension 1, an empty mask measures zero") {
  Canvas c;
  c.segment(10, 200, 390, 200, 0.5);
  CHECK(measure_pattern(c.m, N, N, frame()).dimension == doctest::Approx(1.0).epsilon(0.05));
  const FracturePattern z = measure_pattern(Mask(std::size_t(N) * N, 0), N, N, frame());
  CHECK(z.region_cells == 0);
  CHECK(z.branches == 0);
  CHECK(z.tips == 0);
  CHECK(z.dimension == 0);
}

TEST_CASE("fracture pattern - the opened region is what grew from the borehole") {
  FractureSlice before, after;
  before.nx = after.nx = 20;
  before.ny = after.ny = 1;
  before.cls.assign(20, CellClass::grain);
  // Before: a borehole (cells 0-3) and a pore (cells 10-12). After: the borehole grew to 0-6,
  // the pore to 10-13, and cells 16-18 opened on their own.
  for (int i : {0, 1, 2, 3, 10, 11, 12}) before.cls[i] = CellClass::open_fluid;
  after.cls = before.cls;
  for (int i : {4, 5, 6, 13, 16, 17, 18}) after.cls[i] = CellClass::open_fluid;
  const Mask r = opened_region(before, after, 1, 0, 2);
  for (int i = 0; i < 20; ++i) CHECK(r[i] == (i <= 6 ? 1 : 0));
  // Nothing opened: an empty region, though the borehole is there.
  const Mask none = opened_region(before, before, 1, 0, 2);
  CHECK(std::count(none.begin(), none.end(), 1) == 0);
  // No borehole at the centre (cell 8 is grain): every opened piece counts, but not what
  // was open before (the pore's one new cell, 13, is below the piece size).
  const Mask all = opened_region(before, after, 8, 0, 2);
  for (int i = 0; i < 20; ++i) CHECK(all[i] == ((i >= 4 && i <= 6) || (i >= 16 && i <= 18) ? 1 : 0));
  // Pieces of min_piece cells or fewer are jitter: with 3, nothing opened.
  const Mask jitter = opened_region(before, after, 1, 0, 3);
  CHECK(std::count(jitter.begin(), jitter.end(), 1) == 0);
  FractureSlice other = after;
  other.nx = 10;
  other.ny = 2;
  CHECK_THROWS_AS(opened_region(before, other, 1, 0, 2), InputError);
}

TEST_CASE("fracture pattern - bad input and the displaced-grain count") {
  CHECK_THROWS_AS(measure_pattern(Mask(10, 0), N, N, frame()), InputError);
  PatternFrame f = frame();
  f.cell_radius = 0;
  CHECK_THROWS_AS(measure_pattern(Mask(std::size_t(N) * N, 0), N, N, f), InputError);
  const std::vector<Vec3> x0{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  const std::vector<Vec3> x{Vec3(0.5, 0, 0), Vec3(1, 2, 0), Vec3(2, 0, 1.01)};
  const std::vector<double> d{1, 1, 1};
  CHECK(grains_displaced(x0, x, d) == 2);
  CHECK_THROWS_AS(grains_displaced(x0, x, std::vector<double>{1}), InputError);
}
