#pragma once
// The 2-D Taylor-Green vortex u = -u0 cos(kx) sin(ky), v = u0 sin(kx) cos(ky) on an
// N x N x 1 periodic lattice, and the viscosity measured from its energy decay
// E ~ exp(-4 nu k^2 t) over one e-folding time. Used by the tests and `softsand verify`.
#include "lbm/lattice.hpp"
#include "lbm/solver.hpp"  // CollisionParams

namespace softsand::lbm {

// Kinetic energy sum 1/2 rho |u|^2 over the cells (lattice units).
double kinetic_energy(const Lattice& lat);

struct TaylorGreenDecay {
  double viscosity = 0;  // measured, lattice units
  long steps = 0;        // steps run
};
TaylorGreenDecay measure_taylor_green_decay(const CollisionParams& p, int n, double u0 = 0.01,
                                            Precision precision = Precision::double_precision);

}  // namespace softsand::lbm
