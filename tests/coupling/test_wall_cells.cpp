// DEM walls as lattice cells (coupling/wall_cells.hpp): which cells lie behind a wall.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include "core/error.hpp"
#include "coupling/wall_cells.hpp"

#include <vector>

using namespace softsand;

TEST_CASE("the cells behind a plane and a tilted rectangle are flagged, the others stay fluid") {
  lbm::Lattice lat({6, 4, 5});
  const double dx = 0.5;
  const Vec3 origin(1, 2, 3);
  dem::Wall floor;  // z = 3.9, particles above: cells with centre below it are behind
  floor.origin = Vec3(0, 0, 3.9);
  floor.normal = Vec3::UnitZ();
  dem::Wall side;   // x = 3, facing -x: cells with centre at x > 3 are behind
  side.shape = dem::WallShape::rectangle;
  side.origin = Vec3(3, 0, 0);
  side.normal = -Vec3::UnitX();
  const std::vector<const dem::Wall*> walls{&floor, &side};
  const lbm::Flag id = lat.add_boundary({});
  coupling::mark_behind_walls(lat, id, origin, dx, walls);
  int behind = 0;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 6; ++i) {
        const double x = 1 + (i + 0.5) * dx, z = 3 + (k + 0.5) * dx;
        const bool expect = z < 3.9 || x > 3;
        CHECK((lat.flag(i, j, k) == id) == expect);
        behind += expect;
      }
  CHECK(behind > 0);
  CHECK(behind < 6 * 4 * 5);
}

TEST_CASE("a cylinder wall has no side behind it: refused, naming the wall") {
  lbm::Lattice lat({2, 2, 2});
  dem::Wall c;
  c.shape = dem::WallShape::cylinder;
  c.name = "sleeve";
  const std::vector<const dem::Wall*> walls{&c};
  CHECK_FALSE(coupling::has_back_side(c));
  CHECK_THROWS_WITH_AS(coupling::mark_behind_walls(lat, lbm::solid_flag, Vec3::Zero(), 1.0, walls),
                       doctest::Contains("sleeve"), InputError);
}

TEST_SUITE_END();
