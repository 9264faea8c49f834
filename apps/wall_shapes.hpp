#pragma once
// The wall shapes a case file can name under `walls:`, one table row each: the key, how its
// geometry keys are read, the dem::Wall(s) it becomes, and the face one of its walls pushes
// with as a servo. Every user (the loader, the scene, `check`) goes through the row, so a new
// shape is one row in apps/wall_shapes.cpp (plus, for a new contact geometry, a
// dem::WallShape: dem/README.md).
#include "core/config.hpp"
#include "dem/wall.hpp"

#include <span>
#include <string_view>
#include <vector>

namespace softsand::app {

struct WallSpec;  // apps/dem_case.hpp

struct WallShapeKind {
  std::string_view name;  // the key under walls[i]
  // Reads the shape's geometry keys (walls[i].<name>) into s.
  void (*read)(ConfigNode& geometry, WallSpec& s);
  // The walls it becomes (an octagon: its 8 pistons), before names and materials are set.
  std::vector<dem::Wall> (*make)(const WallSpec& s);
  // Area of the face one wall of the group pushes the grains with, m^2 (0: not known); the
  // time step's estimate of the confining stress of servo walls uses it.
  double (*servo_face_area)(const WallSpec& s);
  // An infinite plane: two opposite ones give the height of a sample (`check`'s estimate).
  bool infinite_plane;
};

std::span<const WallShapeKind> wall_shapes();
std::vector<std::string> wall_shape_names();

}  // namespace softsand::app
