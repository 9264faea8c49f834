#pragma once
// The default contact law of LIGGGHTS `pair gran model hertz tangential history cohesion
// sjkr` as one function on one contact (tests and tools; the force passes compose the slots
// of dem/contact_law.hpp). The laws themselves live in dem/contact/.
#include "core/types.hpp"
#include "dem/contact_law.hpp"
#include "dem/material.hpp"

namespace softsand::dem {

// Result of the repulsive (normal + damping + friction) part of one contact.
struct ContactForce {
  Real fn;  // normal elastic + damping force, N, along en (positive = repulsive); no cohesion
  Vec3 ft;  // tangential force on i, N
};

// One contact through a normal and a tangential slot (the force passes do the same inline).
template <class Normal, class Tangential>
inline ContactForce contact_force(const PairCoeffs& c, const ContactKinematics& k, Vec3& shear, Real dt,
                                  bool update_history) {
  const ContactSprings s = Normal::springs(c, k.reff, k.meff, k.deltan);
  ContactForce out;
  out.fn = s.kn * k.deltan - s.gn * k.vn;
  out.ft = Tangential::force(c, k, s.kt, s.gt, out.fn, shear, dt, update_history);
  return out;
}

// Hertz normal + history tangential (LIGGGHTS defaults: tangential_damping on, limitForce off).
struct HertzHistory {
  static inline ContactForce force(const PairCoeffs& c, const ContactKinematics& k, Vec3& shear, Real dt,
                                   bool update_history) {
    return contact_force<HertzNormal, HistoryTangential>(c, k, shear, dt, update_history);
  }
};

}  // namespace softsand::dem
