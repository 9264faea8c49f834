#pragma once
// Per-cell fields of the current state for output (the VTK writer in core/ takes these):
// interior cells only, x fastest then y then z (ImageData order), SI units.
#include <array>
#include <cstdint>
#include <vector>

#include "lbm/lattice.hpp"
#include "lbm/units.hpp"

namespace softsand::lbm {

struct LatticeMoments {  // lattice units
  std::vector<double> rho, ux, uy, uz;
};

struct FluidFields {  // SI units
  int nx = 0, ny = 0, nz = 0;
  std::vector<double> pressure;   // Pa, gauge (0 at the reference density)
  std::vector<double> velocity;   // m/s, 3 per cell (x, y, z interleaved)
  std::vector<double> density;    // kg/m^3
  std::vector<std::uint8_t> flag; // 0 fluid, else the boundary condition id
};

// Density and (Guo) velocity of every interior cell; non-fluid cells get rho of their
// pressure condition (or 1) and the wall velocity (or 0).
LatticeMoments lattice_moments(const Lattice& lat, std::array<double, 3> body_force);

// Throws InstabilityError (naming the cell) instead of returning a non-finite value.
FluidFields fluid_fields(const Lattice& lat, const LbmUnits& units,
                         std::array<double, 3> body_force);

}  // namespace softsand::lbm
