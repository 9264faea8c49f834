#pragma once
// Rolling-resistance slots "none" and "cdt" (constant directional torque, as LIGGGHTS
// rolling_model_cdt.h / Zhou et al. 1999 model A): a torque of constant magnitude
//   M_r = mu_r R* |Fn|   (Fn: repulsive normal force without cohesion, as the Coulomb limit)
// against the relative rolling velocity w_r = (wi - wj) projected into the tangent plane
// (the torsional part is left free): on i -M_r w_r/|w_r|, on j the opposite (walls: only i).
// A body rolling without slipping on a plane then decelerates at (5/7) mu_r g. The model has
// no spring, so no stiffness and no stored energy: nothing for the time step or measure; at
// rest it chatters (the torque flips each step with the sign of w_r) at an amplitude of
// M_r dt / I in angular velocity, as in LIGGGHTS.
#include "core/types.hpp"
#include "dem/material.hpp"

#include <cmath>
#include <string_view>

namespace softsand::dem {

struct NoRolling {
  static constexpr std::string_view name = "none";
  static constexpr bool enabled = false;
  static inline Vec3 torque(const PairCoeffs&, const Vec3&, Real, Real, const Vec3&) { return Vec3::Zero(); }
};

struct CdtRolling {
  static constexpr std::string_view name = "cdt";
  static constexpr bool enabled = true;
  // Torque on i; en the contact normal, fn the repulsive normal force, wrel = wi - wj.
  static inline Vec3 torque(const PairCoeffs& c, const Vec3& en, Real reff, Real fn, const Vec3& wrel) {
    const Vec3 wr = wrel - wrel.dot(en) * en;
    const Real w2 = wr.squaredNorm();
    if (!(w2 > 0) || c.rolling_friction == 0) return Vec3::Zero();
    return (-c.rolling_friction * reff * std::abs(fn) / std::sqrt(w2)) * wr;
  }
};

}  // namespace softsand::dem
