#pragma once
// Contact laws of LIGGGHTS `pair gran model hertz tangential history cohesion sjkr`, as
// small pure functions on one contact. They never loop; the loops are in dem_system.cpp.
//
// Conventions (as LIGGGHTS' surface_model_default.h): en is the unit normal from j (or from
// the wall's contact point) to i; deltan = Ri + Rj - r > 0 is the overlap; vn = (vi - vj).en
// (< 0 when approaching); vtr is the relative tangential velocity of the contact point,
//   vtr = vt - (cri wi + crj wj) x en,  cri = Ri - deltan/2  (walls: only the particle term).
// Forces are the force ON particle i, in N; for a wall R* = Ri, m* = mi.
//
// Normal (normal_model_hertz.h), SI units:
//   Sn = 2 Y* sqrt(R* deltan), St = 8 G* sqrt(R* deltan), kn = 4/3 Y* sqrt(R* deltan), kt = St
//   gamma_n = -2 sqrt(5/6) beta sqrt(Sn m*), gamma_t = -2 sqrt(5/6) beta sqrt(St m*)
//   Fn = kn deltan - gamma_n vn     (scalar along en; may be negative while separating)
// Tangential (tangential_model_history.h): xi += vtr dt, then xi -= (xi.en) en (projected
//   into the current tangent plane, magnitude not restored, as LIGGGHTS does);
//   Ft = -kt xi; if |Ft| > mu |Fn|: Ft scaled to mu |Fn| and xi = -Ft/kt (no damping while
//   sliding), else Ft -= gamma_t vtr.
// Cohesion (cohesion_model_sjkr.h): F_coh = -Ch A along en (attractive), A the area of the
//   lens cross-section: A = -pi/4 (r-Ri-Rj)(r+Ri-Rj)(r-Ri+Rj)(r+Ri+Rj)/r^2; wall: pi(Ri^2-r^2).
//   The Coulomb limit sees Fn WITHOUT the cohesion term: LIGGGHTS' `tangential_reduce`
//   setting of the sjkr model is off by default, so `sidata.Fn` is not reduced by F_coh.
// Valid for small overlaps (deltan << R); the time step must resolve the contact.
#include "core/types.hpp"

#include <Eigen/Geometry>  // cross products
#include "dem/material.hpp"

#include <cmath>
#include <numbers>

namespace softsand::dem {

// What a contact law needs to know about one touching contact.
struct ContactKinematics {
  Vec3 en;      // unit normal, from j (or wall) to i
  Real deltan;  // overlap, m (> 0)
  Real reff;    // R*, m
  Real meff;    // m*, kg
  Real vn;      // normal relative velocity, m/s
  Vec3 vtr;     // relative tangential velocity at the contact point, m/s
};

// Result of the repulsive (Hertz + damping + friction) part of one contact.
struct ContactForce {
  Real fn;  // Hertz + normal damping, N, along en (positive = repulsive); no cohesion
  Vec3 ft;  // tangential force on i, N
};

// Hertz normal + history tangential (LIGGGHTS defaults: tangential_damping on, limitForce off).
struct HertzHistory {
  // Updates `shear` (the tangential displacement history xi, m) when update_history.
  static inline ContactForce force(const PairCoeffs& c, const ContactKinematics& k, Vec3& shear, Real dt,
                                   bool update_history) {
    const Real sqrtval = std::sqrt(k.reff * k.deltan);
    const Real sn = 2.0 * c.y_eff * sqrtval;
    const Real kn = (4.0 / 3.0) * c.y_eff * sqrtval;
    const Real kt = 8.0 * c.g_eff * sqrtval;              // = St
    const Real gn = c.damp * std::sqrt(sn * k.meff);      // gamma_n
    const Real gt = gn * c.sqrt_st_over_sn;               // gamma_t = damp sqrt(St m*)
    ContactForce out;
    out.fn = kn * k.deltan - gn * k.vn;
    if (update_history) {
      shear += k.vtr * dt;
      shear -= shear.dot(k.en) * k.en;
    }
    const Real ft_fric = c.friction * std::abs(out.fn);
    const Real shr2 = shear.squaredNorm();
    if (kt * kt * shr2 > ft_fric * ft_fric) {
      if (shr2 != 0.0) {
        const Real ratio = ft_fric / (kt * std::sqrt(shr2));
        out.ft = (-kt * ratio) * shear;
        shear = -out.ft / kt;
      } else {
        out.ft.setZero();
      }
    } else {
      out.ft = -kt * shear - gt * k.vtr;
    }
    return out;
  }
};

// Cohesion off: the loops instantiated with it contain no cohesion code.
struct NoCohesion {
  static constexpr bool enabled = false;
  static inline Real pair(Real, Real, Real, Real, Real) { return 0.0; }
  static inline Real wall(Real, Real, Real) { return 0.0; }
};

// SJKR cohesion: normal force -Ch A (N, along en; negative = attractive).
struct SjkrCohesion {
  static constexpr bool enabled = true;
  // ch: Pa; r: centre distance, rinv = 1/r; ri, rj: radii.
  static inline Real pair(Real ch, Real r, Real rinv, Real ri, Real rj) {
    const Real a = -0.25 * std::numbers::pi * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) * (rinv * rinv);
    return -ch * a;
  }
  // r: distance from the particle centre to the wall contact point.
  static inline Real wall(Real ch, Real r, Real ri) { return -ch * std::numbers::pi * (ri * ri - r * r); }
};

// Lens cross-section area of two overlapping spheres at centre distance r (m^2).
inline Real overlap_area(Real r, Real ri, Real rj) {
  return -0.25 * std::numbers::pi * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / (r * r);
}

}  // namespace softsand::dem
