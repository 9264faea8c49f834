#pragma once
// The simulation box: an axis-aligned box, periodic or not per axis. Particles crossing a
// periodic face are wrapped (at neighbour rebuilds); contacts act across periodic faces
// through the minimum image. Particles leaving a non-periodic axis are removed at the next
// neighbour rebuild and reported (DemSystem::lost_particles), never silently lost.
#include "core/error.hpp"
#include "core/types.hpp"

#include <array>
#include <string>

namespace softsand::dem {

struct Domain {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Ones();
  std::array<bool, 3> periodic{false, false, false};

  Vec3 length() const { return hi - lo; }
  Real volume() const { const Vec3 l = length(); return l.x() * l.y() * l.z(); }
  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
  bool inside(const Vec3& p) const {
    for (int a = 0; a < 3; ++a)
      if (!periodic[a] && (p[a] < lo[a] || p[a] > hi[a])) return false;
    return true;
  }
  void validate() const {
    for (int a = 0; a < 3; ++a)
      if (!(hi[a] > lo[a]) || !std::isfinite(lo[a]) || !std::isfinite(hi[a]))
        throw InputError("dem: domain box must have hi > lo on every axis (axis " + std::to_string(a) + ")");
  }
};

}  // namespace softsand::dem
