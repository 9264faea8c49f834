#pragma once
// Fracture area of a Hele-Shaw injection, measured as in Gago, Konstantinou, Biscontin &
// King (after King's image analysis): the grains are mapped onto a box grid (500 x 500 x 8
// over the cell), each grid cell valued in [0, 1] by the fraction of its volume covered by
// grains; in slice k (k = 4) the cells below 0.2 are fluid; fluid clusters of MORE than 10
// cells are open space (fracture); the fracture area at inlet pressure p_i is the open cell
// count after injection minus the count before.
//
// Coverage: a small per-slice sampler, not coupling::sphere_cover. sphere_cover works in
// cubic lattice cells (one radius in cell units); scaling the axes separately would turn
// the sphere into an ellipsoid it cannot take, and the paper's grid is not cubic
// (0.192 x 0.192 x 0.1875 mm). The sampler uses the same rule (full and empty cells exact,
// cut cells by n x n x n sub-cell midpoints); on cubic cells it gives the same counts as
// sphere_cover (tests/coupling/test_fracture_area.cpp). Overlapping grains: min(1, sum).
// Each row of the slice sums its spheres in index order, so the image has the same bits for
// any thread count.
//
// Connectivity: 4 (edge neighbours) by default: a fracture in a Hele-Shaw cell is a
// channel the fluid flows through, and two fluid cells that only touch at a corner are
// separated by grains meeting there, so no fluid passes; 8 (corner neighbours too) joins
// such cells and is offered for comparison.
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "core/types.hpp"

namespace softsand::coupling {

enum class Connectivity { four, eight };

// The measuring grid: box [lo, hi] (m) cut into n cells per axis; slice index along z.
struct FractureGrid {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  std::array<int, 3> n{500, 500, 8};
  int slice = 4;              // k of the slice analysed, 0 <= k < n[2]
  double fluid_below = 0.2;   // a cell is fluid when its coverage is below this
  int min_cluster = 10;       // a fluid cluster is open space when it has more cells than this
  Connectivity connectivity = Connectivity::four;
  int samples = 6;            // sub-cell points per axis in cells cut by a sphere surface
};

// Class of a slice cell.
enum class CellClass : std::uint8_t { grain = 0, fluid = 1, open_fluid = 2 };

// One analysed slice. Cell (i, j) is element i + nx * j (x fastest).
struct FractureSlice {
  int nx = 0, ny = 0;
  double cell_area = 0;             // dx * dy, m^2
  std::vector<double> coverage;     // covered fraction of each cell, in [0, 1]
  std::vector<CellClass> cls;       // class of each cell
  Index open_cells = 0;             // cells of clusters larger than min_cluster
  int clusters = 0;                 // number of those clusters
  Index largest_cluster = 0;        // cells of the largest of them (0 if none)
};

// Coverage of slice g.slice by spheres of centres x and radii r (SI). Throws InputError on a
// bad grid, non-finite centres, non-positive radii or x, r of different lengths.
std::vector<double> slice_coverage(const FractureGrid& g, std::span<const Vec3> x, std::span<const double> r);

// Classifies a coverage image of g.n[0] x g.n[1] cells (fluid, open clusters).
FractureSlice classify_slice(const FractureGrid& g, std::vector<double> coverage);

// slice_coverage then classify_slice.
FractureSlice measure_slice(const FractureGrid& g, std::span<const Vec3> x, std::span<const double> r);

struct FractureArea {
  Index cells = 0;              // after.open_cells - before.open_cells (may be negative)
  double m2 = 0;                // cells * cell_area
  Index new_open_cells = 0;     // cells open after injection that were not open before
  int clusters_before = 0, clusters_after = 0;  // open clusters ("stronger packs branch more")
  Index largest_after = 0;      // cells of the largest open cluster after injection
};

// The paper's fracture area. Throws InputError if the slices are of different grids.
FractureArea fracture_area(const FractureSlice& before, const FractureSlice& after);

// Writes the slice as an RGB PNG, each cell as scale x scale pixels, y up: grains brown,
// fluid light blue, fracture red. Fracture = open cells of `after`; with `before`, only
// those not open before (open space that was already there is drawn as fluid). Written
// under a temporary name and renamed. Throws InputError on non-finite coverage, bad classes
// or mismatched slices, IoError if the file cannot be written.
void write_fracture_png(const std::filesystem::path& path, const FractureSlice& after,
                        const FractureSlice* before = nullptr, int scale = 1);

}  // namespace softsand::coupling
