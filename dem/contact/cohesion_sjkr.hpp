#pragma once
// Cohesion slots "none" and "sjkr" (LIGGGHTS cohesion_model_sjkr.h): F_coh = -Ch A along en
// (attractive), A the area of the lens cross-section:
//   A = -pi/4 (r-Ri-Rj)(r+Ri-Rj)(r-Ri+Rj)(r+Ri+Rj)/r^2;  wall: pi (Ri^2 - r^2)
// (r the centre distance, or the distance from the centre to the wall contact point).
#include "core/types.hpp"

#include <numbers>
#include <string_view>

namespace softsand::dem {

// Lens cross-section area of two overlapping spheres at centre distance r (m^2).
inline Real overlap_area(Real r, Real ri, Real rj) {
  return -0.25 * std::numbers::pi * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / (r * r);
}

// Cohesion off: the loops instantiated with it contain no cohesion code.
struct NoCohesion {
  static constexpr std::string_view name = "none";
  static constexpr bool enabled = false;
  static inline Real pair(Real, Real, Real, Real, Real) { return 0.0; }
  static inline Real wall(Real, Real, Real) { return 0.0; }
  static inline Real area(Real, Real, Real) { return 0.0; }
  static inline Real wall_stiffness(Real, Real, Real) { return 0.0; }
};

// SJKR cohesion: normal force -Ch A (N, along en; negative = attractive).
struct SjkrCohesion {
  static constexpr std::string_view name = "sjkr";
  static constexpr bool enabled = true;
  // ch: Pa; r: centre distance, rinv = 1/r; ri, rj: radii.
  static inline Real pair(Real ch, Real r, Real rinv, Real ri, Real rj) {
    const Real a = -0.25 * std::numbers::pi * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) * (rinv * rinv);
    return -ch * a;
  }
  // r: distance from the particle centre to the wall contact point.
  static inline Real wall(Real ch, Real r, Real ri) { return -ch * std::numbers::pi * (ri * ri - r * r); }
  // |dF/d(dn)| of the wall cohesion at overlap dn (r = ri - dn): 2 pi Ch (ri - dn), N/m.
  static inline Real wall_stiffness(Real ch, Real ri, Real dn) { return 2.0 * std::numbers::pi * ch * (ri - dn); }
  // The area at overlap dn of spheres ri and rj (rj = 0: a wall), for force balances.
  static inline Real area(Real ri, Real rj, Real dn) {
    if (rj <= 0) return std::numbers::pi * (ri * ri - (ri - dn) * (ri - dn));
    return overlap_area(ri + rj - dn, ri, rj);
  }
};

}  // namespace softsand::dem
