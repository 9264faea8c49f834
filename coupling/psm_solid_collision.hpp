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
//
// Measured (docs/verify/psm_variants.md): on fixed spheres SC3 has the smallest drag error
// at 6-8 cells per diameter (-8% at 8 cells, c = 0.343, tau = 1, against SC1's -29%), SC2
// the largest. But SC3 makes the force twice as stiff in the particle's velocity (u_s
// enters both terms), and with the explicit force update a light grain diverges: ten
// Cate's sphere (density ratio 1.16) is stopped by the DEM watchdog within 600 steps at
// 8 cells per diameter, where SC1 settles. Hence SC1 stays the default.
#include <bit>
#include <cstdint>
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

// An equilibrium f^eq(rho, u) split over the pairs of opposite directions (i, o = i + 9),
// i = 1..9, for the solid collisions:
//   f_i^eq = w_i rho + even_i + odd_i,   f_o^eq = w_i rho + even_i - odd_i,
//   even_i = w_i rho (9/2 (c_i.u)^2 - 3/2 u^2),   odd_i = 3 w_i rho c_i.u,
// and the rest direction f_0^eq = w_0 rho + even_0. Every Omega^s is a difference of
// populations and equilibria of one density, so the w_i rho terms cancel exactly and are
// never formed; one c_i.u serves both directions of a pair, and the fluid's parts are the
// same expressions as the base operator's (the compiler shares them with Trt).
struct EquilibriumParts {
  double rho;
  double even[10];
  double odd[10];  // odd[0] is unused (the rest velocity is 0)
};

[[gnu::always_inline]] inline void equilibrium_parts(double rho, double ux, double uy, double uz,
                                                     EquilibriumParts& e) {
  using lbm::w;
  const double usq = 1.5 * (ux * ux + uy * uy + uz * uz);
  e.rho = rho;
  e.even[0] = w[0] * rho * -usq;
  e.odd[0] = 0.0;
  lbm::static_for<9>([&](auto I) {
    constexpr int i = I + 1;
    const double cu = lbm::cdot<i>(ux, uy, uz);
    e.even[i] = w[i] * rho * (4.5 * cu * cu - usq);
    e.odd[i] = w[i] * rho * 3.0 * cu;
  });
}

// The populations of the pair (i, o = i + 9) less their rest-state weight w_i rho (which
// cancels in every Omega^s), for the policies that need them one by one.
template <int i>
[[gnu::always_inline]] inline void deviations(const double (&f)[lbm::Q], double rho, double& ni, double& no) {
  const double wr = lbm::w[i] * rho;
  ni = f[i] - wr;
  no = f[lbm::opposite(i)] - wr;
}

// Every solid collision here (and SolidFullyCovered below) is linear in a pair's even and odd
// non-equilibria, e = (n_i + n_o) / 2 - even_i and a = (f_i - f_o) / 2 - odd_i (n = f - w rho),
// and in the solid's equilibrium against the fluid's, dE = even_s - even and dO = odd_s - odd:
//   (Omega_i + Omega_o) / 2 = even_solid dE + even_neq e,
//   (Omega_i - Omega_o) / 2 = odd_solid dO + odd_neq a,
// and Omega_0 = even_solid dE_0 + even_neq e_0 at rest (e_0 = n_0 - even_0). linear() gives
// the four coefficients, with which the dense PSM kernel writes the whole update of a cell in
// closed form (psm_collision.hpp); pair() and rest() below are the formulas themselves, which
// the per-entry code evaluates (tests/coupling/test_psm_variants.cpp: the two agree).
struct LinearSolid {
  double even_solid, even_neq, odd_solid, odd_neq;
};

// Each policy gives Omega^s of the rest direction (rest) and of a pair i, o = i + 9
// (pair<i>, i = 1..9) from the pre-collision populations f and the equilibrium parts of the
// fluid (fl, at u) and of the solid (so, at u_s); the formulas above, rearranged on the parts.
struct SolidNebb {
  LinearSolid linear() const { return {1.0, 0.0, 1.0, -2.0}; }
  // Omega_i = (f_o - f_i) + (even_s - even) + (odd_s + odd), Omega_o = (f_i - f_o) +
  // (even_s - even) - (odd_s + odd)
  template <int i>
  [[gnu::always_inline]] void pair(const double (&f)[lbm::Q], const EquilibriumParts& fl, const EquilibriumParts& so,
                                   double& om_i, double& om_o) const {
    constexpr int o = lbm::opposite(i);
    const double g = f[o] - f[i], d = so.even[i] - fl.even[i], s = so.odd[i] + fl.odd[i];
    om_i = (g + d) + s;
    om_o = (d - g) - s;
  }
  [[gnu::always_inline]] double rest(const double (&)[lbm::Q], const EquilibriumParts& fl,
                                     const EquilibriumParts& so) const {
    return so.even[0] - fl.even[0];
  }
};

struct SolidSuperposition {
  double keep = 0;  // 1 - 1/tau: the share of the fluid's non-equilibrium kept by a collision
  LinearSolid linear() const { return {1.0, keep - 1.0, 1.0, keep - 1.0}; }
  // with n_i = f_i - w_i rho: Omega_i = (even_s + odd_s - n_i) + keep (n_i - even - odd)
  template <int i>
  [[gnu::always_inline]] void pair(const double (&f)[lbm::Q], const EquilibriumParts& fl, const EquilibriumParts& so,
                                   double& om_i, double& om_o) const {
    double ni, no;
    deviations<i>(f, fl.rho, ni, no);
    om_i = ((so.even[i] + so.odd[i]) - ni) + keep * (ni - (fl.even[i] + fl.odd[i]));
    om_o = ((so.even[i] - so.odd[i]) - no) + keep * (no - (fl.even[i] - fl.odd[i]));
  }
  [[gnu::always_inline]] double rest(const double (&f)[lbm::Q], const EquilibriumParts& fl,
                                     const EquilibriumParts& so) const {
    const double n0 = f[0] - lbm::w[0] * fl.rho;
    return (so.even[0] - n0) + keep * (n0 - fl.even[0]);
  }
};

struct SolidEquilibriumBounceBack {
  LinearSolid linear() const { return {0.0, 0.0, 2.0, -2.0}; }
  // Omega_i = (f_o - f_i) + 2 odd_s, Omega_o = (f_i - f_o) - 2 odd_s
  template <int i>
  [[gnu::always_inline]] void pair(const double (&f)[lbm::Q], const EquilibriumParts&, const EquilibriumParts& so,
                                   double& om_i, double& om_o) const {
    constexpr int o = lbm::opposite(i);
    const double g = f[o] - f[i], s = 2.0 * so.odd[i];
    om_i = g + s;
    om_o = -g - s;
  }
  [[gnu::always_inline]] double rest(const double (&)[lbm::Q], const EquilibriumParts&,
                                     const EquilibriumParts&) const {
    return 0.0;
  }
};

// The solid collision of a fully covered cell (B = 1, inside a grain), used there in place of
// the policy when the coupling relaxes such cells (CouplingOptions::relax_fully_covered):
//   Omega_i = [feqs_i + keep e_i] - f_i,   e_i = (fneq_i + fneq_o) / 2, fneq = f - feq,
// i.e. the solid's equilibrium plus the even (stress) part of the non-equilibrium, decayed by
// keep per step; the odd part is dropped. Why: SC1 and SC3 return the whole non-equilibrium
// reversed (f_i <- feqs_i + fneq_o), so a grain's interior keeps any stress it is given and,
// with it, any density change: the fluid there has no pressure response. Sources of second
// order in the solid velocity (a spinning grain: ~(omega dt)^2 a step), a grain that cuts a
// no-slip plate (its u_s has a normal component there, and a flow past it is amplified
// tenfold in its cells), then accumulate without bound, and in heleshaw_paper the density of
// such cells ran away (docs/heleshaw/results.md). With the stress decaying at 2% a step the
// interior follows the surrounding pressure (tests/coupling/test_psm_interior.cpp), the
// momentum exchange of the step is that of the policy (the post-collision momentum is
// rho u_s in both: the even part carries none), and mass is conserved (sum_i e_i = 0).
// keep = 0.98 is the largest of those tried (0.98, 0.95, 0.9, 0.8) and bounds the drift in
// those tests; the drag on Zick & Homsy's arrays moves by at most 0.5 points (coupling/README.md).
struct SolidFullyCovered {
  double keep = 0.98;
  LinearSolid linear() const { return {1.0, keep - 1.0, 1.0, -1.0}; }
  // with n = f - w rho and the fluid's parts: e_i = (n_i + n_o) / 2 - even_i,
  // Omega_i = (even_s + keep e) + odd_s - n_i, Omega_o = (even_s + keep e) - odd_s - n_o
  template <int i>
  [[gnu::always_inline]] void pair(const double (&f)[lbm::Q], const EquilibriumParts& fl, const EquilibriumParts& so,
                                   double& om_i, double& om_o) const {
    double ni, no;
    deviations<i>(f, fl.rho, ni, no);
    const double even = so.even[i] + keep * (0.5 * (ni + no) - fl.even[i]);
    om_i = (even + so.odd[i]) - ni;
    om_o = (even - so.odd[i]) - no;
  }
  [[gnu::always_inline]] double rest(const double (&f)[lbm::Q], const EquilibriumParts& fl,
                                     const EquilibriumParts& so) const {
    const double n0 = f[0] - lbm::w[0] * fl.rho;
    return (so.even[0] + keep * (n0 - fl.even[0])) - n0;
  }
};

// Omega^s of every direction into om (the kernels' order: rest, then the pairs).
template <class Solid>
[[gnu::always_inline]] inline void solid_omegas(const Solid& solid, const double (&f)[lbm::Q],
                                                const EquilibriumParts& fl, const EquilibriumParts& so,
                                                double (&om)[lbm::Q]) {
  om[0] = solid.rest(f, fl, so);
  lbm::static_for<9>([&](auto I) {
    constexpr int i = I + 1;
    solid.template pair<i>(f, fl, so, om[i], om[lbm::opposite(i)]);
  });
}

// a if c else b, on the bits: a ternary becomes a branch in GCC's IR, and with trapping
// math the arithmetic sunk into it is not if-converted back (a loop would not vectorise).
[[gnu::always_inline]] inline double bit_select(bool c, double a, double b) {
  const std::uint64_t m = std::uint64_t(0) - std::uint64_t(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}

// Omega^s of a cell that may be fully covered: the policy's where it is not, SolidFullyCovered
// where it is (full), branch-free. In general both are computed and one is selected.
template <class Solid>
[[gnu::always_inline]] inline void solid_omegas(const Solid& solid, const SolidFullyCovered& interior, bool full,
                                                const double (&f)[lbm::Q], const EquilibriumParts& fl,
                                                const EquilibriumParts& so, double (&om)[lbm::Q]) {
  double in[lbm::Q];
  solid_omegas(solid, f, fl, so, om);
  solid_omegas(interior, f, fl, so, in);
  lbm::static_for<lbm::Q>([&](auto I) { om[I] = bit_select(full, in[I], om[I]); });
}

// The default policy (SC1) takes the fully covered rule as a correction of its own Omega,
// which costs about half of computing both: with E = (n_i + n_o) / 2 - even_i (the even
// non-equilibrium e_i) and A = (n_i - n_o) / 2 - odd_i (the odd one),
//   Omega_full - Omega_SC1 = (keep - 1) E + A for i, (keep - 1) E - A for o,
// and (keep - 1)(n_0 - even_0) for the rest direction; both factors are 0 where not full.
[[gnu::always_inline]] inline void solid_omegas(const SolidNebb& solid, const SolidFullyCovered& interior, bool full,
                                                const double (&f)[lbm::Q], const EquilibriumParts& fl,
                                                const EquilibriumParts& so, double (&om)[lbm::Q]) {
  using lbm::w;
  solid_omegas(solid, f, fl, so, om);
  const double me = bit_select(full, interior.keep - 1.0, 0.0), ma = bit_select(full, 1.0, 0.0);
  om[0] += me * ((f[0] - w[0] * fl.rho) - fl.even[0]);
  lbm::static_for<9>([&](auto I) {
    constexpr int i = I + 1, o = lbm::opposite(i);
    const double e = 0.5 * ((f[i] + f[o]) - 2.0 * w[i] * fl.rho) - fl.even[i];
    const double a = 0.5 * (f[i] - f[o]) - fl.odd[i];
    const double pe = me * e, pa = ma * a;
    om[i] += pe + pa;
    om[o] += pe - pa;
  });
}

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
