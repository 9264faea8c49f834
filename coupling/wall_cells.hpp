#pragma once
// DEM walls as lattice cells: the cells that lie behind walls, where the fluid cannot be
// (outside a compacted octagon, below a piston). Pure geometry on the lattice's cell centres,
// evaluated once, where the walls are when it is called; the walls do not follow later.
#include <span>

#include "core/types.hpp"
#include "dem/wall.hpp"
#include "lbm/lattice.hpp"

namespace softsand::coupling {

// True when a wall has a back side that can hide cells (planes and rectangles, the latter
// taken as their infinite plane); a cylinder has none.
bool has_back_side(const dem::Wall& w);

// True when `centre` lies behind any of `walls` (on the side its normal points away from).
bool behind_any(const Vec3& centre, std::span<const dem::Wall* const> walls);

// Flags with `id` every cell whose centre (origin + (i + 1/2) dx, ...) lies behind any of
// `walls`. Throws InputError, naming the wall, for a wall without a back side.
void mark_behind_walls(lbm::Lattice& lattice, lbm::Flag id, const Vec3& origin, double dx,
                       std::span<const dem::Wall* const> walls);

}  // namespace softsand::coupling
