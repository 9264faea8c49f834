#pragma once
// What the fused stream-collide kernel hands to a collision operator for one cell, and the
// forcing policies. A collision operator is a small struct with a constructor that derives
// its rates once, and a member template
//     template <bool Forced> void collide(Cell& c) const;
// which replaces c.f (populations after streaming) by the post-collision populations.
// The kernel has already computed rho and the Guo velocity u = (sum_i c_i f_i + F/2)/rho.
// A wrapper (e.g. the partially saturated cells of coupling/) can call the wrapped
// operator on a copy of the Cell and blend the results; c.n identifies the cell for its
// per-cell arrays (solid fraction, particle velocity).
#include "core/types.hpp"
#include "lbm/d3q19.hpp"

namespace softsand::lbm {

struct Cell {
  double f[Q];             // populations: pre-collision on entry, post-collision on exit
  double rho;              // density sum_i f_i (lattice units)
  double ux, uy, uz;       // Guo velocity (sum_i c_i f_i + F/2) / rho
  double Fx, Fy, Fz;       // body force density (lattice units), zero when unforced
  Index n;                 // linear index of the cell in the padded lattice
};

// The rates at which an operator relaxes the even and the odd non-equilibrium of a pair of
// opposite directions (collision.hpp; Bgk: both 1/tau, Trt: omega_plus and omega_minus), with
// Guo forcing weighted (1 - rate / 2) in each part: all that a wrapper needs to write the
// collision in closed form (the PSM kernel, coupling/psm_collision.hpp). Regularized has none
// (its collision projects the non-equilibrium first).
struct EvenOddRates {
  double even, odd;
};

// No body force: the force terms are removed at compile time.
struct NoForce {
  static constexpr bool active = false;
  void at(Index, double& fx, double& fy, double& fz) const { fx = fy = fz = 0.0; }
};

// The same force density everywhere (lattice units: rho * acceleration * dt^2 / dx).
struct UniformForce {
  static constexpr bool active = true;
  double x = 0, y = 0, z = 0;
  void at(Index, double& fx, double& fy, double& fz) const {
    fx = x;
    fy = y;
    fz = z;
  }
};

// A force density per cell, indexed by the padded linear index (three SoA arrays).
struct CellForce {
  static constexpr bool active = true;
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  void at(Index n, double& fx, double& fy, double& fz) const {
    fx = x[n];
    fy = y[n];
    fz = z[n];
  }
};

// Second-order equilibrium f_i^eq = w_i rho (1 + 3 c.u + 9/2 (c.u)^2 - 3/2 u^2).
[[gnu::always_inline]] inline void equilibrium(double rho, double ux, double uy, double uz, double (&feq)[Q]) {
  const double usq = 1.5 * (ux * ux + uy * uy + uz * uz);
  static_for<Q>([&](auto I) {
    constexpr int i = I;
    const double cu = cdot<i>(ux, uy, uz);
    feq[i] = w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - usq);
  });
}

// Density and Guo velocity of a population set with force density F.
[[gnu::always_inline]] inline void moments(const double (&f)[Q], double Fx, double Fy, double Fz, double& rho,
                    double& ux, double& uy, double& uz) {
  double r = 0, jx = 0, jy = 0, jz = 0;
  static_for<Q>([&](auto I) {
    constexpr int i = I;
    r += f[i];
    if constexpr (cx[i] > 0) jx += f[i];
    if constexpr (cx[i] < 0) jx -= f[i];
    if constexpr (cy[i] > 0) jy += f[i];
    if constexpr (cy[i] < 0) jy -= f[i];
    if constexpr (cz[i] > 0) jz += f[i];
    if constexpr (cz[i] < 0) jz -= f[i];
  });
  const double inv = 1.0 / r;
  rho = r;
  ux = (jx + 0.5 * Fx) * inv;
  uy = (jy + 0.5 * Fy) * inv;
  uz = (jz + 0.5 * Fz) * inv;
}

}  // namespace softsand::lbm
