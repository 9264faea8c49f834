#pragma once
// The solid collision Omega^s of the PSM (psm_collision.hpp) as value policies: the three
// operators compared by Owen, Leonardi & Feng (2011, Int. J. Numer. Meth. Eng. 87 66) and
// offered by waLBerla / lbmpy as SC1-SC3. For direction i (o its opposite), pre-collision
// f, fluid equilibrium feq = f^eq(rho, u), solid equilibrium feqs = f^eq(rho, u_s):
//
//   nonequilibrium_bounce_back (SC1, Noble & Torczynski 1998; the default)
//       Omega_i^s = [f_o - feq_o] - [f_i - feqs_i]
//   superposition (SC2, Holdych et al. / Cook et al.: the fluid collision replaced by the
//   solid's equilibrium plus the relaxed non-equilibrium)
//       Omega_i^s = [feqs_i - f_i] + (1 - 1/tau) [f_i - feq_i]
//   solid_equilibrium_bounce_back (SC3: the bounce-back of the non-equilibrium measured
//   against the solid's equilibrium in both directions)
//       Omega_i^s = [f_o - feqs_o] - [f_i - feqs_i]
//
// Each conserves mass (sum_i Omega_i^s = 0: feq and feqs share rho), so the momentum the
// particle hands over is sum_i c_i B_s Omega_i^s for any of them and the exchange stays
// balanced to round-off. With TRT, tau in SC2 is tau_plus (the viscous rate).
// SC1 keeps the exact expression of the original kernel (the default's bits are unchanged).
//
// Measured (docs/verify/psm_variants.md): on fixed spheres SC3 has the smallest drag error
// at 6-8 cells per diameter (-8% at 8 cells, c = 0.343, tau = 1, against SC1's -29%), SC2
// the largest. But SC3 makes the force twice as stiff in the particle's velocity (u_s
// enters both terms), and with the explicit force update a light grain diverges: ten
// Cate's sphere (density ratio 1.16) is stopped by the DEM watchdog within 600 steps at
// 8 cells per diameter, where SC1 settles. Hence SC1 stays the default.
#include <variant>

#include "lbm/d3q19.hpp"

namespace softsand::coupling {

enum class SolidCollision { nonequilibrium_bounce_back, superposition, solid_equilibrium_bounce_back };

inline const char* to_string(SolidCollision s) {
  switch (s) {
    case SolidCollision::superposition: return "superposition";
    case SolidCollision::solid_equilibrium_bounce_back: return "solid_equilibrium_bounce_back";
    default: return "nonequilibrium_bounce_back";
  }
}

struct SolidNebb {
  template <int i>
  [[gnu::always_inline]] double omega(const double (&f)[lbm::Q], const double (&feq)[lbm::Q],
                                      const double (&feqs)[lbm::Q]) const {
    constexpr int o = lbm::opposite(i);
    return (f[o] - feq[o]) - (f[i] - feqs[i]);
  }
};

struct SolidSuperposition {
  double keep = 0;  // 1 - 1/tau: the share of the fluid's non-equilibrium kept by a collision
  template <int i>
  [[gnu::always_inline]] double omega(const double (&f)[lbm::Q], const double (&feq)[lbm::Q],
                                      const double (&feqs)[lbm::Q]) const {
    return (feqs[i] - f[i]) + keep * (f[i] - feq[i]);
  }
};

struct SolidEquilibriumBounceBack {
  template <int i>
  [[gnu::always_inline]] double omega(const double (&f)[lbm::Q], const double (&)[lbm::Q],
                                      const double (&feqs)[lbm::Q]) const {
    constexpr int o = lbm::opposite(i);
    return (f[o] - feqs[o]) - (f[i] - feqs[i]);
  }
};

using SolidPolicy = std::variant<SolidNebb, SolidSuperposition, SolidEquilibriumBounceBack>;

// The policy for a choice; tau is the viscous relaxation time (tau_plus with TRT).
inline SolidPolicy solid_policy(SolidCollision s, double tau) {
  switch (s) {
    case SolidCollision::superposition: return SolidSuperposition{1.0 - 1.0 / tau};
    case SolidCollision::solid_equilibrium_bounce_back: return SolidEquilibriumBounceBack{};
    default: return SolidNebb{};
  }
}

}  // namespace softsand::coupling
