#pragma once
// What a contact law needs to know about one touching contact.
//
// Conventions (as LIGGGHTS' surface_model_default.h): en is the unit normal from j (or from
// the wall's contact point) to i; deltan = Ri + Rj - r > 0 is the overlap; vn = (vi - vj).en
// (< 0 when approaching); vtr is the relative tangential velocity of the contact point,
//   vtr = vt - (cri wi + crj wj) x en,  cri = Ri - deltan/2  (walls: only the particle term).
// Forces are the force ON particle i, in N; for a wall R* = Ri, m* = mi.
#include "core/types.hpp"

namespace softsand::dem {

struct ContactKinematics {
  Vec3 en;      // unit normal, from j (or wall) to i
  Real deltan;  // overlap, m (> 0)
  Real reff;    // R*, m
  Real meff;    // m*, kg
  Real vn;      // normal relative velocity, m/s
  Vec3 vtr;     // relative tangential velocity at the contact point, m/s
};

}  // namespace softsand::dem
