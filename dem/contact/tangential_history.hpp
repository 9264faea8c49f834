#pragma once
// Tangential slot "history": LIGGGHTS tangential_model_history.h (tangential_damping on,
// limitForce off). xi += vtr dt, then xi -= (xi.en) en (projected into the current tangent
// plane, magnitude not restored); Ft = -kt xi; if |Ft| > mu |Fn|: Ft scaled to mu |Fn| and
// xi = -Ft/kt (no damping while sliding), else Ft -= gamma_t vtr. Fn is the repulsive normal
// force without cohesion (LIGGGHTS' `tangential_reduce off`).
// A frictionless pair (mu = 0) carries no tangential force and no history: the limit test
// is |kt xi| >= mu |Fn|, where LIGGGHTS has >, which at mu = 0 is false while xi = 0 and so
// applies the unlimited tangential dashpot at a contact's first evaluation (a kick that spun
// grains sliding on a frictionless wall, tests/dem/test_contact_laws.cpp). The two differ
// only at exact equality otherwise.
#include "core/types.hpp"
#include "dem/contact/kinematics.hpp"
#include "dem/material.hpp"

#include <cmath>
#include <string_view>

namespace softsand::dem {

struct HistoryTangential {
  static constexpr std::string_view name = "history";
  // Returns the tangential force on i; updates `shear` (the history xi, m) when update_history.
  static inline Vec3 force(const PairCoeffs& c, const ContactKinematics& k, Real kt, Real gt, Real fn, Vec3& shear,
                           Real dt, bool update_history) {
    if (update_history) {
      shear += k.vtr * dt;
      shear -= shear.dot(k.en) * k.en;
    }
    const Real ft_fric = c.friction * std::abs(fn);
    const Real shr2 = shear.squaredNorm();
    Vec3 ft;
    if (kt * kt * shr2 >= ft_fric * ft_fric) {  // >=: see the note on mu = 0 above
      if (shr2 != 0.0) {
        const Real ratio = ft_fric / (kt * std::sqrt(shr2));
        ft = (-kt * ratio) * shear;
        shear = -ft / kt;
      } else {
        ft.setZero();
      }
    } else {
      ft = -kt * shear - gt * k.vtr;
    }
    return ft;
  }
};

}  // namespace softsand::dem
