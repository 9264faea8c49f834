#pragma once
// Normal slot "hertz": LIGGGHTS normal_model_hertz.h, SI units.
//   Sn = 2 Y* sqrt(R* dn), St = 8 G* sqrt(R* dn), kn = 4/3 Y* sqrt(R* dn) (secant), kt = St
//   gamma_n = damp sqrt(Sn m*), gamma_t = damp sqrt(St m*), damp = -2 sqrt(5/6) beta
// so that Fn = kn dn - gamma_n vn. The damping ratio against the tangent stiffness Sn is
// damp / 2 at every overlap (the restitution does not depend on the impact speed).
#include "core/types.hpp"
#include "dem/material.hpp"

#include <cmath>
#include <numbers>
#include <string_view>

namespace softsand::dem {

// Springs and dashpots of one contact at its overlap; what every normal slot returns.
struct ContactSprings {
  Real kn;  // secant normal stiffness: elastic normal force = kn dn, N/m
  Real kt;  // tangential spring, N/m
  Real gn;  // normal dashpot, N s/m
  Real gt;  // tangential dashpot, N s/m
};

// Largest overlap of an undamped head-on collision at relative speed v.
inline Real hertz_max_overlap(Real reff, Real meff, Real yeff, Real speed) {
  return std::pow(15.0 * meff * speed * speed / (16.0 * yeff * std::sqrt(reff)), 0.4);
}
// Its duration: t_c = 2 (dn_max/v) (2/5) B(2/5, 1/2) = 2.9432... dn_max / v.
inline Real hertz_contact_time(Real reff, Real meff, Real yeff, Real speed) {
  const Real b = std::exp(std::lgamma(0.4) + std::lgamma(0.5) - std::lgamma(0.9));
  return 2.0 * 0.4 * b * hertz_max_overlap(reff, meff, yeff, speed) / speed;
}

struct HertzNormal {
  static constexpr std::string_view name = "hertz";
  static inline ContactSprings springs(const PairCoeffs& c, Real reff, Real meff, Real dn) {
    // The constant factors are PairCoeffs' products (4/3 Y* etc.), the same bits as
    // multiplying left to right here.
    const Real sqrtval = std::sqrt(reff * dn);
    const Real sn = c.two_y_eff * sqrtval;
    ContactSprings s;
    s.kn = c.four_thirds_y_eff * sqrtval;
    s.kt = c.eight_g_eff * sqrtval;           // = St
    s.gn = c.damp * std::sqrt(sn * meff);     // gamma_n
    s.gt = s.gn * c.sqrt_st_over_sn;          // gamma_t = damp sqrt(St m*)
    return s;
  }
  // Tangent stiffness dFn/d(dn) = Sn (for the time step).
  static inline Real stiffness(const PairCoeffs& c, Real reff, Real dn) { return 2 * c.y_eff * std::sqrt(reff * dn); }
  static inline Real elastic_force(const PairCoeffs& c, Real reff, Real dn) {
    return (4.0 / 3.0) * c.y_eff * std::sqrt(reff) * std::pow(dn, 1.5);
  }
  static inline Real energy(const PairCoeffs& c, Real reff, Real dn) {
    return (8.0 / 15.0) * c.y_eff * std::sqrt(reff) * std::pow(dn, 2.5);
  }
  // Damping ratio against the tangent stiffness (normal branch).
  static inline Real damping_ratio(const PairCoeffs& c) { return 0.5 * c.damp; }
  // Duration of an undamped head-on collision at relative speed v.
  static inline Real contact_time(const PairCoeffs& c, Real reff, Real meff, Real v) {
    return hertz_contact_time(reff, meff, c.y_eff, v);
  }
};

}  // namespace softsand::dem
