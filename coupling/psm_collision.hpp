#pragma once
// Partially saturated cells (PSM, Noble & Torczynski 1998, Int. J. Mod. Phys. C 9 1189) as a
// decorator around any collision operator of lbm/collision.hpp (OpenLB's shape: PSM wraps
// the base collision, it is not a separate lattice):
//
//   f_i <- f_i + (1 - B) Omega_i^fluid + sum_s B_s Omega_i^s
//
//   Omega^fluid = Op(f) - f   the base operator's full collision incl. Guo forcing
//   Omega_i^s   = [f_{-i} - f_{-i}^eq(rho, u)] - [f_i - f_i^eq(rho, u_s)]
//                 non-equilibrium bounce-back against the local solid velocity
//                 u_s = v + omega x r at the cell centre of particle s
//   B = sum_s B_s = B(eps, tau), eps = min(1, sum_s eps_s), B_s = B eps_s / sum eps.
//
// Momentum handed to the fluid by particle s in this cell and step (lattice units):
//   dP_s = B_s sum_i c_i Omega_i^s ;   force on particle s: F_s = -dP_s (per time step).
// The fluid part conserves momentum (and with the Guo source adds F (1 - B)), Omega^s
// conserves mass exactly, so the fluid receives exactly -sum_s F_s: the momentum balance
// is exact to round-off (tests/coupling).
//
// Valid with: Bgk (the operator B(eps, tau) was derived for), Trt (B uses tau = tau_plus,
// the viscous rate; the odd rate enters only Omega^fluid) and Regularized (Omega^fluid is
// the regularized collision; Omega^s is unchanged). The NT weighting is built for BGK: with
// TRT/regularized the effective wall location in partially covered cells differs slightly
// (a few % in drag at 6-8 cells per diameter; tests/coupling quantifies it for TRT).
//
// The per-cell data are cell-major (CSR over padded cell indices, see ParticleMap): entries
// [start[n], start[n+1]) belong to cell n, in particle-index order. collide() writes only
// the force slots of its own cell's entries, so a parallel stream-collide stays
// deterministic. Cells without particles take the base operator unchanged (one branch).
#include <cstdint>

#include "lbm/cell.hpp"

namespace softsand::coupling {

// What the kernel reads and writes, per cell-major entry (all arrays owned by ParticleMap).
struct PsmTables {
  const std::int32_t* start = nullptr;  // padded cells + 1
  const double* b = nullptr;            // B_s
  const double* usx = nullptr;          // solid velocity at the cell centre (lattice units)
  const double* usy = nullptr;
  const double* usz = nullptr;
  double* fx = nullptr;                 // force on the particle from this cell and step
  double* fy = nullptr;
  double* fz = nullptr;
};

template <class Op>
struct Psm {
  Op base;
  PsmTables t;

  template <bool Forced>
  [[gnu::always_inline]] void collide(lbm::Cell& c) const {
    using namespace softsand::lbm;
    const std::int32_t b = t.start[c.n], e = t.start[c.n + 1];
    if (b == e) {
      base.template collide<Forced>(c);
      return;
    }
    partial<Forced>(c, b, e);
  }

 private:
  // Adds B_s Omega^s of entry k to c.f (pre-collision f0, fluid equilibrium feq) and
  // stores minus the momentum it hands to the fluid as the entry's force.
  [[gnu::always_inline]] void solid_part(lbm::Cell& c, const double (&f0)[lbm::Q], const double (&feq)[lbm::Q],
                                          std::int32_t k) const {
    using namespace softsand::lbm;
    double feqs[Q];
    equilibrium(c.rho, t.usx[k], t.usy[k], t.usz[k], feqs);
    const double bs = t.b[k];
    double px = 0, py = 0, pz = 0;
    static_for<Q>([&](auto I) {
      constexpr int i = I;
      constexpr int o = opposite(i);
      const double om = bs * ((f0[o] - feq[o]) - (f0[i] - feqs[i]));
      c.f[i] += om;
      if constexpr (cx[i] > 0) px += om;
      if constexpr (cx[i] < 0) px -= om;
      if constexpr (cy[i] > 0) py += om;
      if constexpr (cy[i] < 0) py -= om;
      if constexpr (cz[i] > 0) pz += om;
      if constexpr (cz[i] < 0) pz -= om;
    });
    t.fx[k] = -px;
    t.fy[k] = -py;
    t.fz[k] = -pz;
  }

  template <bool Forced>
  [[gnu::noinline]] void partial(lbm::Cell& c, std::int32_t b, std::int32_t e) const {
    using namespace softsand::lbm;
    double f0[Q], feq[Q];
    static_for<Q>([&](auto I) { f0[I] = c.f[I]; });
    equilibrium(c.rho, c.ux, c.uy, c.uz, feq);
    double btot = 0;
    for (std::int32_t k = b; k < e; ++k) btot += t.b[k];
    if (btot < 1.0) {  // fully covered cells (B = 1) skip the fluid collision: its weight is 0
      base.template collide<Forced>(c);  // c.f = Op(f)
      const double wf = 1.0 - btot;
      static_for<Q>([&](auto I) { c.f[I] = f0[I] + wf * (c.f[I] - f0[I]); });
    }
    for (std::int32_t k = b; k < e; ++k) solid_part(c, f0, feq, k);
  }
};

}  // namespace softsand::coupling
