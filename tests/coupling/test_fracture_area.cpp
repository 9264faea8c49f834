// The paper's fracture-area measurement: coverage of a slice, fluid clusters, the area
// difference, the PNG. Layouts with answers known without the code under test.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <unistd.h>

#include <tbb/global_control.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include "core/error.hpp"
#include "coupling/fracture_area.hpp"
#include "coupling/solid_fraction.hpp"

using namespace softsand;
using namespace softsand::coupling;

namespace {

// Simple cubic array of radius R at spacing s = 1.2 R over nx_s x ny_s sites, centres at
// (m + 1/2) s from lo, three layers with the middle one on the mid-plane of slice 4. At this
// overlap (s < sqrt(2) R) the four grains around a pore throat close it in that plane;
// touching grains (s = 2 R) would leave 21% of it open. Sites for which drop(mx, my)
// is true in the middle layer are left out.
struct Pack {
  std::vector<Vec3> x;
  std::vector<double> r;
  FractureGrid g;
};

constexpr double R = 0.5e-3, S = 1.2 * R;

template <class Drop>
Pack sc_pack(int nx_s, int ny_s, int cells_per_r, Drop drop) {
  Pack p;
  const double h = R / cells_per_r;
  p.g.n = {int(std::lround(nx_s * S / h)), int(std::lround(ny_s * S / h)), 8};
  p.g.lo = Vec3::Zero();
  p.g.hi = Vec3(nx_s * S, ny_s * S, 8 * h);
  const double zc = 4.5 * h;
  for (int l = -1; l <= 1; ++l)
    for (int my = 0; my < ny_s; ++my)
      for (int mx = 0; mx < nx_s; ++mx) {
        if (l == 0 && drop(mx, my)) continue;
        p.x.emplace_back((mx + 0.5) * S, (my + 0.5) * S, zc + l * S);
        p.r.push_back(R);
      }
  return p;
}

Pack sc_pack(int nx_s, int ny_s, int cells_per_r) {
  return sc_pack(nx_s, ny_s, cells_per_r, [](int, int) { return false; });
}

// Hand-made coverage image: 1 (grain) everywhere, 0 at the listed cells.
FractureSlice classify_holes(const FractureGrid& g, const std::vector<std::array<int, 2>>& holes) {
  std::vector<double> cov(std::size_t(g.n[0]) * std::size_t(g.n[1]), 1.0);
  for (const auto& c : holes) cov[std::size_t(c[0]) + std::size_t(g.n[0]) * std::size_t(c[1])] = 0.0;
  return classify_slice(g, std::move(cov));
}

FractureGrid unit_grid(int nx, int ny) {
  FractureGrid g;
  g.n = {nx, ny, 8};
  g.hi = Vec3(nx * 1e-4, ny * 1e-4, 8e-4);
  return g;
}

std::filesystem::path temp_dir() {
  const auto dir = std::filesystem::temp_directory_path() / ("softsand_test_fracture_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("fracture - empty box is one open cluster of nx by ny cells") {
  FractureGrid g;
  g.n = {40, 30, 8};
  g.hi = Vec3(4e-3, 6e-3, 1e-3);
  const FractureSlice s = measure_slice(g, {}, {});
  CHECK(s.nx == 40);
  CHECK(s.ny == 30);
  CHECK(s.clusters == 1);
  CHECK(s.open_cells == 1200);
  CHECK(s.largest_cluster == 1200);
  CHECK(s.cell_area == doctest::Approx(1e-4 * 2e-4).epsilon(1e-12));
  for (double c : s.coverage) CHECK(c == 0.0);
  for (auto c : s.cls) CHECK(c == CellClass::open_fluid);
}

TEST_CASE("fracture - overlapping simple cubic array leaves no fluid in the slice") {
  const Pack p = sc_pack(10, 11, 10);
  const FractureSlice s = measure_slice(p.g, p.x, p.r);
  double lo = 1;
  for (double c : s.coverage) lo = std::min(lo, c);
  std::printf("fracture: SC array s = 1.2 R, %d x %d cells: min coverage %.3f\n", s.nx, s.ny, lo);
  CHECK(lo > 0.9);
  CHECK(s.open_cells == 0);
  CHECK(s.clusters == 0);
  for (auto c : s.cls) CHECK(c == CellClass::grain);
}

TEST_CASE("fracture - channel of removed spheres matches the analytic channel area") {
  // Rows 4, 5, 6 of 11 removed: the fluid band lies between rows 3 and 7 (centres 2 S from
  // its middle line), where at offset u from the nearest column the grains reach to
  // sqrt(R^2 - u^2) from their centres (the next column is farther in both rows). Per
  // period S: area = 2 int_{-S/2}^{S/2} (2 S - sqrt(R^2 - u^2)) du.
  const int periods = 10, cpr = 10;
  const Pack p = sc_pack(periods, 11, cpr, [](int, int my) { return my >= 4 && my <= 6; });
  const FractureSlice s = measure_slice(p.g, p.x, p.r);
  const double a = S / 2;
  const double area = periods * (4 * S * S - 2 * (a * std::sqrt(R * R - a * a) + R * R * std::asin(a / R)));
  const double expected = area / s.cell_area;
  const double boundary = 2.0 * s.nx;  // cells along the two scalloped edges (at least)
  std::printf("fracture: channel %lld cells, analytic %.1f (%+.2f%%), %d cluster(s), boundary cells >= %.0f\n",
              (long long)s.open_cells, expected, 100 * (s.open_cells / expected - 1), s.clusters, boundary);
  CHECK(s.clusters == 1);
  CHECK(s.largest_cluster == s.open_cells);
  // Within the discretisation: at most half a cell per boundary cell. A fluid cell must be
  // 80% uncovered, so the count sits a little below the area (about 0.3 cell per edge cell).
  CHECK(std::abs(s.open_cells - expected) < 0.5 * boundary);
  CHECK(s.open_cells < expected);
}

TEST_CASE("fracture - holes of up to min_cluster cells are not counted") {
  FractureGrid g = unit_grid(40, 20);
  // Isolated holes of 1, 4 and 10 cells (not counted: more than 10 needed), one of 11.
  std::vector<std::array<int, 2>> holes = {{2, 2}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) holes.push_back({6 + i, 2 + j});
  for (int i = 0; i < 10; ++i) holes.push_back({12 + i, 5});
  for (int i = 0; i < 11; ++i) holes.push_back({12 + i, 12});
  const FractureSlice s = classify_holes(g, holes);
  CHECK(s.open_cells == 11);
  CHECK(s.clusters == 1);
  Index fluid_small = 0;
  for (auto c : s.cls) fluid_small += c == CellClass::fluid;
  CHECK(fluid_small == 15);
  g.min_cluster = 9;  // now the 10-cell hole counts too
  CHECK(classify_holes(g, holes).open_cells == 21);

  // Single grains left out of the array open pores of a few cells only.
  const Pack p = sc_pack(10, 10, 5, [](int mx, int my) { return mx % 3 == 1 && my % 3 == 1; });
  const FractureSlice t = measure_slice(p.g, p.x, p.r);
  Index pore = 0;
  for (auto c : t.cls) pore += c == CellClass::fluid;
  std::printf("fracture: 9 single grains removed: %lld fluid cells in small pores, %lld open\n", (long long)pore,
              (long long)t.open_cells);
  CHECK(pore >= 9);
  CHECK(pore <= 9 * 10);
  CHECK(t.open_cells == 0);
  CHECK(t.clusters == 0);
}

TEST_CASE("fracture - 4 and 8 connectivity on a diagonal staircase") {
  FractureGrid g = unit_grid(20, 20);
  std::vector<std::array<int, 2>> stairs;
  for (int q = 0; q < 12; ++q) stairs.push_back({3 + q, 4 + q});  // cells meet at corners only
  const FractureSlice four = classify_holes(g, stairs);
  CHECK(g.connectivity == Connectivity::four);  // the default
  CHECK(four.open_cells == 0);
  CHECK(four.clusters == 0);
  g.connectivity = Connectivity::eight;
  const FractureSlice eight = classify_holes(g, stairs);
  CHECK(eight.open_cells == 12);
  CHECK(eight.clusters == 1);
  CHECK(eight.largest_cluster == 12);
}

TEST_CASE("fracture - area is the open count after minus before") {
  // Before: a pre-existing open pocket (a 3 x 3 block of grains missing). After: the same
  // pocket plus the channel of the previous test, far from it.
  auto pocket = [](int mx, int my) { return mx >= 1 && mx <= 3 && my >= 8 && my <= 10; };
  auto channel = [](int, int my) { return my >= 4 && my <= 6; };
  const Pack pb = sc_pack(10, 12, 10, pocket);
  const Pack pa = sc_pack(10, 12, 10, [&](int mx, int my) { return pocket(mx, my) || channel(mx, my); });
  const Pack pc = sc_pack(10, 12, 10, channel);
  const FractureSlice before = measure_slice(pb.g, pb.x, pb.r), after = measure_slice(pa.g, pa.x, pa.r),
                      only = measure_slice(pc.g, pc.x, pc.r);
  const FractureArea fa = fracture_area(before, after);
  std::printf("fracture: before %lld (%d cluster), after %lld (%d clusters): area %lld cells = %.3f mm^2\n",
              (long long)before.open_cells, before.clusters, (long long)after.open_cells, after.clusters,
              (long long)fa.cells, fa.m2 * 1e6);
  CHECK(before.clusters == 1);
  CHECK(before.open_cells > 10);
  CHECK(after.clusters == 2);
  CHECK(fa.clusters_before == 1);
  CHECK(fa.clusters_after == 2);
  CHECK(fa.cells == only.open_cells);  // the pocket is unchanged, its cells cancel
  CHECK(fa.new_open_cells == fa.cells);
  CHECK(fa.largest_after == std::max(only.open_cells, before.open_cells));
  CHECK(fa.m2 == doctest::Approx(double(fa.cells) * after.cell_area).epsilon(1e-14));
  CHECK(fracture_area(after, before).cells == -fa.cells);
  CHECK_THROWS_AS(fracture_area(before, measure_slice(unit_grid(5, 5), {}, {})), InputError);
}

TEST_CASE("fracture - single sphere coverage summed over a slice matches the analytic volume") {
  // The volume of a sphere between two planes: pi [R^2 z - z^3 / 3] over the clipped slab.
  auto slab_volume = [](double r, double za, double zb) {
    za = std::max(za, -r);
    zb = std::min(zb, r);
    if (zb <= za) return 0.0;
    auto f = [r](double z) { return r * r * z - z * z * z / 3; };
    return std::numbers::pi * (f(zb) - f(za));
  };
  struct Case {
    const char* name;
    Vec3 cell;  // m
  };
  const double rp = 0.68e-3;  // the paper's mean grain radius
  std::mt19937 rng(11);
  for (const Case& c : {Case{"paper 0.192 x 0.192 x 0.1875 mm", Vec3(0.192e-3, 0.192e-3, 0.1875e-3)},
                        Case{"anisotropic 0.10 x 0.15 x 0.12 mm", Vec3(0.10e-3, 0.15e-3, 0.12e-3)}}) {
    FractureGrid g;
    g.n = {30, 30, 8};
    g.hi = c.cell.cwiseProduct(Vec3(30, 30, 8));
    const double z0 = g.slice * c.cell[2], z1 = z0 + c.cell[2];
    std::uniform_real_distribution<double> ux(0.4 * g.hi[0], 0.6 * g.hi[0]), uz(z0 - 0.6 * rp, z1 + 0.6 * rp);
    double worst = 0, worst_area = 0;
    for (int t = 0; t < 30; ++t) {
      // The first centre on the mid-plane of the slice, the others anywhere the sphere cuts it.
      const Vec3 x(ux(rng), ux(rng), t == 0 ? 0.5 * (z0 + z1) : uz(rng));
      const std::vector<double> cov = slice_coverage(g, std::span<const Vec3>(&x, 1), std::vector<double>{rp});
      double sum = 0;
      for (double v : cov) sum += v;
      const double exact = slab_volume(rp, z0 - x[2], z1 - x[2]);
      worst = std::max(worst, std::abs(sum * c.cell.prod() / exact - 1));
      // Against the great circle: the slab's mean section is smaller by pi h_z^2 / 12
      // (0.6% on the paper's cells), so this is within 1% too, not exact.
      if (t == 0) worst_area = std::abs(sum * c.cell[0] * c.cell[1] / (std::numbers::pi * rp * rp) - 1);
    }
    std::printf("fracture: %s: worst slab-volume error %.3f%% (30 centres), circle area %.3f%%\n", c.name,
                100 * worst, 100 * worst_area);
    CHECK(worst < 0.01);
    CHECK(worst_area < 0.01);
  }

  // On cubic unit cells the sampler counts exactly what sphere_cover counts.
  FractureGrid g;
  g.n = {20, 20, 8};
  g.hi = Vec3(20, 20, 8);
  GridShape shape;
  shape.n = {20, 20, 8};
  shape.periodic = {false, false, false};
  std::uniform_real_distribution<double> u(7.0, 13.0), uz(2.0, 6.0);
  int mismatches = 0, compared = 0;
  for (int t = 0; t < 20; ++t) {
    const Vec3 x(u(rng), u(rng), uz(rng));
    const std::vector<double> cov = slice_coverage(g, std::span<const Vec3>(&x, 1), std::vector<double>{3.0});
    std::vector<CellCover> cells;
    sphere_cover({x[0], x[1], x[2]}, 3.0, shape, g.samples, cells);
    std::vector<double> ref(cov.size(), 0.0);
    for (const CellCover& c : cells)
      if (c.ijk[2] == g.slice) ref[std::size_t(c.ijk[0]) + 20 * std::size_t(c.ijk[1])] = c.eps;
    for (std::size_t c = 0; c < cov.size(); ++c) {
      mismatches += cov[c] != ref[c];
      compared += ref[c] > 0;
    }
  }
  CHECK(compared > 0);
  CHECK(mismatches == 0);
}

TEST_CASE("fracture - coverage is the same for 1 and 2 threads on the paper grid") {
  // The paper's cell (9.6 x 9.6 cm, 1.5 mm) and grid, a jittered square layer of grains of
  // 0.68 mm mean radius overlapping their neighbours, with a few random gaps.
  FractureGrid g;
  g.hi = Vec3(0.096, 0.096, 1.5e-3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3), rad(0.6e-3, 0.76e-3), keep(0, 1);
  std::vector<Vec3> x;
  std::vector<double> r;
  const double sp = 1.1e-3;
  for (double yy = 0.5 * sp; yy < g.hi[1]; yy += sp)
    for (double xx = 0.5 * sp; xx < g.hi[0]; xx += sp) {
      if (keep(rng) < 0.03) continue;
      x.emplace_back(xx + jitter(rng), yy + jitter(rng), 0.75e-3 + jitter(rng));
      r.push_back(rad(rng));
    }
  std::vector<double> cov[2];
  double seconds[2];
  for (int threads : {1, 2}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    const auto t0 = std::chrono::steady_clock::now();
    cov[threads - 1] = slice_coverage(g, x, r);
    seconds[threads - 1] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  CHECK(cov[0] == cov[1]);  // bitwise
  const auto t0 = std::chrono::steady_clock::now();
  const FractureSlice s = classify_slice(g, cov[1]);
  const double tc = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fracture: paper grid, %zu grains: coverage %.3f s (1 thread) / %.3f s (2), labelling %.3f s, "
              "%d open clusters, %lld open cells\n",
              x.size(), seconds[0], seconds[1], tc, s.clusters, (long long)s.open_cells);
  CHECK(s.nx == 500);
  CHECK(s.cell_area == doctest::Approx(0.192e-3 * 0.192e-3).epsilon(1e-12));
}

TEST_CASE("fracture - png is written atomically and reads back with three colours") {
  const auto dir = temp_dir();
  const auto file = dir / "fracture.png";
  FractureGrid g = unit_grid(30, 20);
  std::vector<std::array<int, 2>> pocket, channel;
  for (int i = 2; i < 7; ++i)
    for (int j = 2; j < 7; ++j) pocket.push_back({i, j});
  pocket.push_back({20, 4});  // a one-cell pore
  for (int i = 0; i < 30; ++i) channel.push_back({i, 12});
  std::vector<std::array<int, 2>> both = pocket;
  both.insert(both.end(), channel.begin(), channel.end());
  const FractureSlice before = classify_holes(g, pocket), after = classify_holes(g, both);
  const int k = 3;
  write_fracture_png(file, after, &before, k);

  std::ifstream in(file, std::ios::binary);
  unsigned char head[24] = {};
  in.read(reinterpret_cast<char*>(head), 24);
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  CHECK(std::equal(sig, sig + 8, head));
  auto be32 = [&](int o) { return (head[o] << 24) | (head[o + 1] << 16) | (head[o + 2] << 8) | head[o + 3]; };
  CHECK(be32(16) == 30 * k);  // IHDR width, height
  CHECK(be32(20) == 20 * k);
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += e.path().extension() == ".png" ? 1 : 100;
  CHECK(entries == 1);  // no temporary left behind

  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  CHECK(dims[0] == 30 * k);
  CHECK(dims[1] == 20 * k);
  REQUIRE(img->GetNumberOfScalarComponents() == 3);
  auto rgb = [&](int i, int j) {  // centre pixel of cell (i, j)
    const auto* p = static_cast<unsigned char*>(img->GetScalarPointer(i * k + 1, j * k + 1, 0));
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  const auto grain_c = rgb(10, 2), pocket_c = rgb(4, 4), pore_c = rgb(20, 4), frac_c = rgb(15, 12);
  CHECK(pocket_c == pore_c);  // pre-existing open space and small pores: fluid
  CHECK(grain_c != pocket_c);
  CHECK(frac_c != pocket_c);
  CHECK(frac_c != grain_c);
  CHECK(rgb(0, 12) == frac_c);
  CHECK(rgb(29, 12) == frac_c);
  CHECK(rgb(29, 19) == grain_c);
  // Without "before", all open space is fracture.
  write_fracture_png(dir / "after.png", after, nullptr, k);
  reader->SetFileName((dir / "after.png").c_str());
  reader->Modified();
  reader->Update();
  img = reader->GetOutput();
  CHECK(rgb(4, 4) == frac_c);
  CHECK(rgb(20, 4) == pore_c);

  // Non-finite input is refused and leaves nothing behind; so is a missing folder.
  FractureSlice bad = after;
  bad.coverage[7] = std::nan("");
  CHECK_THROWS_AS(write_fracture_png(dir / "bad.png", bad), InputError);
  CHECK(!std::filesystem::exists(dir / "bad.png"));
  CHECK_THROWS_AS(write_fracture_png(dir / "no_such" / "x.png", after), IoError);
  CHECK_THROWS_AS(write_fracture_png(dir / "x.png", after, nullptr, 0), InputError);
  std::filesystem::remove_all(dir);
}

TEST_CASE("fracture - bad input is refused") {
  FractureGrid g = unit_grid(10, 10);
  const std::vector<Vec3> x = {Vec3(1e-4, 1e-4, 4.5e-4)};
  CHECK_THROWS_AS(slice_coverage(g, x, std::vector<double>{0.0}), InputError);
  CHECK_THROWS_AS(slice_coverage(g, x, std::vector<double>{}), InputError);
  CHECK_THROWS_AS(slice_coverage(g, std::vector<Vec3>{Vec3(std::nan(""), 0, 0)}, std::vector<double>{1e-4}),
                  InputError);
  FractureGrid h = g;
  h.slice = 8;
  CHECK_THROWS_AS(slice_coverage(h, x, std::vector<double>{1e-4}), InputError);
  h = g;
  h.hi[2] = h.lo[2];
  CHECK_THROWS_AS(slice_coverage(h, x, std::vector<double>{1e-4}), InputError);
  CHECK_THROWS_AS(classify_slice(g, std::vector<double>(99, 0.0)), InputError);
  std::vector<double> nan_img(100, 0.0);
  nan_img[3] = std::nan("");
  CHECK_THROWS_AS(classify_slice(g, nan_img), InputError);
  // Grains far outside the box are simply not in the slice.
  const std::vector<Vec3> far = {Vec3(1e30, -1e30, 4.5e-4)};
  CHECK(measure_slice(g, far, std::vector<double>{1e-4}).open_cells == 100);
}
