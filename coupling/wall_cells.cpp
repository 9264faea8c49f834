#include "coupling/wall_cells.hpp"

#include "core/error.hpp"

namespace softsand::coupling {

bool has_back_side(const dem::Wall& w) { return w.shape != dem::WallShape::cylinder; }

bool behind_any(const Vec3& centre, std::span<const dem::Wall* const> walls) {
  for (const dem::Wall* w : walls)
    if ((centre - w->origin).dot(w->normal) < 0) return true;
  return false;
}

void mark_behind_walls(lbm::Lattice& lattice, lbm::Flag id, const Vec3& origin, double dx,
                       std::span<const dem::Wall* const> walls) {
  for (const dem::Wall* w : walls)
    if (!has_back_side(*w)) throw InputError("wall '" + w->name + "' is a cylinder: it has no side behind it");
  if (walls.empty()) return;
  lattice.mark(id, [&](int i, int j, int k) {
    return behind_any(Vec3(origin.x() + (i + 0.5) * dx, origin.y() + (j + 0.5) * dx, origin.z() + (k + 0.5) * dx),
                      walls);
  });
}

}  // namespace softsand::coupling
