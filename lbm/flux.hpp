#pragma once
// Exact mass fluxes through the boundaries of a lattice, for mass balances (inflow =
// outflow + storage) of open flows such as an injection cell.
//
// In a step, a fluid cell x pulls f_i from s = x - c_i. When s is a boundary slot, f_i is
// what the boundary returned (mass in) and f*_{-i}(x), which streamed from x into s, is
// lost to the fluid (mass out). Collision conserves mass (also with PSM and Guo forcing),
// so the fluid's mass changes by exactly the sum over boundary links of (in - out): the
// balance closes to round-off. Periodic faces move mass between interior cells only.
#include <vector>

#include "lbm/lattice.hpp"

namespace softsand::lbm {

// Net lattice mass (density x cell volume, lattice units) that entered the fluid through
// each boundary condition in the last step, indexed by boundary id (index 0 unused).
// Call right after a step: it reads the in/out values its boundary pass recorded per link
// (LinkList::in, out); zeros before the first step.
std::vector<double> boundary_inflow(const Lattice& lat);

// Mass of the fluid cells in the current (post-collision) state, lattice units. Its change
// over a step equals the sum of boundary_inflow. Needs a finalized lattice (0 before).
double fluid_mass(const Lattice& lat);

}  // namespace softsand::lbm
