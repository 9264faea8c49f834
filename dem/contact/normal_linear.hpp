#pragma once
// Normal slot "linear": a linear spring-dashpot (as LIGGGHTS normal_model_hooke, with the
// stiffness derived differently, see below).
//   kn = (4/3) Y* R* sqrt(x)   the Hertz secant stiffness at the reference overlap x R*
//                              (x = MaterialTable::linear_reference_overlap(), default 1%:
//                              the laws agree at that overlap; kn scales with R* like Hertz)
//   kt = (4 G*/Y*) kn          the same tangential/normal ratio as Hertz-Mindlin
//   gamma_n = 2 zeta sqrt(kn m*), gamma_t = 2 zeta sqrt(kt m*), zeta = -beta
// With Fn = kn dn - gamma_n vn (allowed to pull while separating, as Hertz here and LIGGGHTS)
// a head-on collision is a damped oscillator: contact time pi / (w0 sqrt(1 - zeta^2)),
// w0 = sqrt(kn / m*), and restitution exp(-zeta w0 t_c) = e exactly, at any speed.
#include "core/types.hpp"
#include "dem/contact/normal_hertz.hpp"
#include "dem/material.hpp"

#include <cmath>
#include <numbers>
#include <string_view>

namespace softsand::dem {

struct LinearNormal {
  static constexpr std::string_view name = "linear";
  static inline Real kn(const PairCoeffs& c, Real reff) { return c.linear_kn_per_reff * reff; }
  static inline ContactSprings springs(const PairCoeffs& c, Real reff, Real meff, Real /*dn*/) {
    ContactSprings s;
    s.kn = kn(c, reff);
    s.kt = c.st_over_sn * s.kn;
    s.gn = -2.0 * c.beta * std::sqrt(s.kn * meff);
    s.gt = s.gn * c.sqrt_st_over_sn;
    return s;
  }
  static inline Real stiffness(const PairCoeffs& c, Real reff, Real /*dn*/) { return kn(c, reff); }
  static inline Real elastic_force(const PairCoeffs& c, Real reff, Real dn) { return kn(c, reff) * dn; }
  static inline Real energy(const PairCoeffs& c, Real reff, Real dn) { return 0.5 * kn(c, reff) * dn * dn; }
  static inline Real damping_ratio(const PairCoeffs& c) { return -c.beta; }
  // Undamped contact time pi sqrt(m*/kn) (independent of the speed).
  static inline Real contact_time(const PairCoeffs& c, Real reff, Real meff, Real /*v*/) {
    return std::numbers::pi * std::sqrt(meff / kn(c, reff));
  }
};

}  // namespace softsand::dem
