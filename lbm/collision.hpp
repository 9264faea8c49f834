#pragma once
// Collision operators (policies for the fused kernel, see cell.hpp), all with Guo forcing
// (Guo, Zheng & Shi 2002, Phys. Rev. E 65 046308):
//   S_i = w_i [3 (c_i - u) + 9 (c_i.u) c_i] . F
// Kinematic viscosity in lattice units nu = (tau - 1/2) / 3 for all of them; they differ
// in how the non-hydrodynamic ("ghost") moments are relaxed, which decides stability as
// tau -> 1/2.
//
// - Bgk:  f_i* = f_i - (f_i - f_i^eq)/tau + (1 - 1/(2 tau)) S_i. Unstable as tau -> 1/2
//         at any appreciable velocity.
// - Trt:  two relaxation times (Ginzburg 2008): even part with 1/tau, odd part with
//         1/tau_minus, Lambda = (tau - 1/2)(tau_minus - 1/2). Lambda = 3/16 puts a
//         half-way bounce-back wall exactly half-way for Poiseuille flow (exact parabola);
//         Lambda = 1/4 is the most stable choice.
// - Regularized: Latt & Chopard (2006), Math. Comput. Simul. 72 165: the non-equilibrium
//         part g_i = f_i - f_i^eq + S_i/2 (the part free of the forcing error) is projected
//         onto its second-order Hermite moment Pi^neq before relaxation:
//           f_i* = f_i^eq + (1 - 1/tau) g_i^(2) + S_i/2,
//           g_i^(2) = 9/2 w_i (c_i c_i - I/3) : Pi^neq,  Pi^neq = sum_i c_i c_i g_i.
//         All ghost moments are reset every step (like an MRT with ghost rates 1), which
//         damps the high-wavenumber noise that destroys BGK and TRT near tau = 1/2.
//         (For BGK the same split reads f_i* = f_i^eq + (1 - 1/tau) g_i + S_i/2.)
#include <stdexcept>

#include "lbm/cell.hpp"

namespace softsand::lbm {

// The operators by kind and name, their factory and stability limits: collision_table.hpp.

struct Bgk {
  double omega;  // 1/tau
  explicit Bgk(double tau) : omega(1.0 / tau) {}
  EvenOddRates even_odd_rates() const { return {omega, omega}; }

  template <bool Forced>
  [[gnu::always_inline]] void collide(Cell& c) const {
    const double usq = 1.5 * (c.ux * c.ux + c.uy * c.uy + c.uz * c.uz);
    const double rw = c.rho * omega;
    [[maybe_unused]] const double kf = 1.0 - 0.5 * omega;
    [[maybe_unused]] const double uF = c.ux * c.Fx + c.uy * c.Fy + c.uz * c.Fz;
    static_for<Q>([&](auto I) {
      constexpr int i = I;
      const double cu = cdot<i>(c.ux, c.uy, c.uz);
      const double feq_w = w[i] * rw * (1.0 + 3.0 * cu + 4.5 * cu * cu - usq);
      double fi = c.f[i] - omega * c.f[i] + feq_w;
      if constexpr (Forced) {
        const double cF = cdot<i>(c.Fx, c.Fy, c.Fz);
        fi += kf * w[i] * (3.0 * (cF - uF) + 9.0 * cu * cF);
      }
      c.f[i] = fi;
    });
  }
};

struct Trt {
  double omega_plus;   // 1/tau: sets the viscosity
  double omega_minus;  // 1/tau_minus: from the magic parameter Lambda
  Trt(double tau, double lambda)
      : omega_plus(1.0 / tau), omega_minus(1.0 / (lambda / (tau - 0.5) + 0.5)) {
    if (!(lambda > 0)) throw std::invalid_argument("TRT magic parameter must be > 0");
  }
  EvenOddRates even_odd_rates() const { return {omega_plus, omega_minus}; }

  template <bool Forced>
  [[gnu::always_inline]] void collide(Cell& c) const {
    const double usq = 1.5 * (c.ux * c.ux + c.uy * c.uy + c.uz * c.uz);
    const double kp = 1.0 - 0.5 * omega_plus, km = 1.0 - 0.5 * omega_minus;
    [[maybe_unused]] const double uF = c.ux * c.Fx + c.uy * c.Fy + c.uz * c.Fz;
    {  // rest population: even only
      const double eq = w[0] * c.rho * (1.0 - usq);
      double f0 = c.f[0] - omega_plus * (c.f[0] - eq);
      if constexpr (Forced) f0 += kp * w[0] * (-3.0 * uF);
      c.f[0] = f0;
    }
    static_for<9>([&](auto I) {
      constexpr int i = I + 1;
      constexpr int o = opposite(i);
      const double cu = cdot<i>(c.ux, c.uy, c.uz);
      const double eqp = w[i] * c.rho * (1.0 + 4.5 * cu * cu - usq);
      const double eqm = w[i] * c.rho * 3.0 * cu;
      const double fp = 0.5 * (c.f[i] + c.f[o]), fm = 0.5 * (c.f[i] - c.f[o]);
      double dp = -omega_plus * (fp - eqp), dm = -omega_minus * (fm - eqm);
      if constexpr (Forced) {
        const double cF = cdot<i>(c.Fx, c.Fy, c.Fz);
        dp += kp * w[i] * (9.0 * cu * cF - 3.0 * uF);
        dm += km * w[i] * 3.0 * cF;
      }
      c.f[i] += dp + dm;
      c.f[o] += dp - dm;
    });
  }
};

struct Regularized {
  double omega;  // 1/tau
  explicit Regularized(double tau) : omega(1.0 / tau) {}

  template <bool Forced>
  [[gnu::always_inline]] void collide(Cell& c) const {
    const double usq = 1.5 * (c.ux * c.ux + c.uy * c.uy + c.uz * c.uz);
    [[maybe_unused]] const double uF = c.ux * c.Fx + c.uy * c.Fy + c.uz * c.Fz;
    double feq[Q], half_s[Q];
    double pxx = 0, pyy = 0, pzz = 0, pxy = 0, pxz = 0, pyz = 0;
    static_for<Q>([&](auto I) {
      constexpr int i = I;
      const double cu = cdot<i>(c.ux, c.uy, c.uz);
      feq[i] = w[i] * c.rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - usq);
      double g = c.f[i] - feq[i];
      if constexpr (Forced) {
        const double cF = cdot<i>(c.Fx, c.Fy, c.Fz);
        half_s[i] = 0.5 * w[i] * (3.0 * (cF - uF) + 9.0 * cu * cF);
        g += half_s[i];
      }
      if constexpr (cx[i] != 0) pxx += g;
      if constexpr (cy[i] != 0) pyy += g;
      if constexpr (cz[i] != 0) pzz += g;
      if constexpr (cx[i] * cy[i] > 0) pxy += g;
      if constexpr (cx[i] * cy[i] < 0) pxy -= g;
      if constexpr (cx[i] * cz[i] > 0) pxz += g;
      if constexpr (cx[i] * cz[i] < 0) pxz -= g;
      if constexpr (cy[i] * cz[i] > 0) pyz += g;
      if constexpr (cy[i] * cz[i] < 0) pyz -= g;
    });
    const double k = 4.5 * (1.0 - omega);
    const double trace3 = (pxx + pyy + pzz) * (1.0 / 3.0);
    static_for<Q>([&](auto I) {
      constexpr int i = I;
      // (c c - I/3) : Pi with only the nonzero products of c_i.
      double qp = -trace3;
      if constexpr (cx[i] != 0) qp += pxx;
      if constexpr (cy[i] != 0) qp += pyy;
      if constexpr (cz[i] != 0) qp += pzz;
      if constexpr (cx[i] * cy[i] != 0) qp += 2.0 * cx[i] * cy[i] * pxy;
      if constexpr (cx[i] * cz[i] != 0) qp += 2.0 * cx[i] * cz[i] * pxz;
      if constexpr (cy[i] * cz[i] != 0) qp += 2.0 * cy[i] * cz[i] * pyz;
      double fi = feq[i] + k * w[i] * qp;
      if constexpr (Forced) fi += half_s[i];
      c.f[i] = fi;
    });
  }
};

}  // namespace softsand::lbm
