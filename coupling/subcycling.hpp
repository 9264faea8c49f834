#pragma once
// DEM sub-cycling under the LBM step, and the coupling report printed by `softsand check`.
//
// The fluid step dt_lbm is fixed by the lattice (dx, tau, nu); the DEM needs dt_dem below
// its stability limit (dem/time_step.hpp). N DEM steps run per LBM step with
// dt_dem = dt_lbm / N, the hydrodynamic forces of the LBM step held constant over them
// (waLBerla's PSM holds them likewise). N is the case's value, or the smallest integer
// with dt_lbm / N <= the DEM's recommended step.
#include <string>

#include "core/types.hpp"

namespace softsand::coupling {

struct SubcyclingInput {
  double dt_lbm = 0;             // s
  double dt_dem_recommended = 0; // s (dem::recommend_time_step(...).recommended)
  double dt_dem_limit = 0;       // s, stability limit (0: unknown)
  int substeps = 0;              // from the case; 0: choose
  double dx = 0;                 // m
  double min_diameter = 0;       // m, smallest particle
  double mean_diameter = 0;      // m
};

struct SubcyclingReport {
  int substeps = 1;
  double dt_lbm = 0, dt_dem = 0;
  double ratio = 0;               // dt_lbm / dt_dem_recommended
  double cells_per_diameter = 0;  // mean diameter / dx
  double cells_per_min_diameter = 0;
  bool under_resolved = false;    // below 6 cells per (mean) diameter
  std::string text;               // for `softsand check`
};

// Throws InputError for non-positive inputs or when a given substeps puts dt_dem above
// the DEM stability limit (the message gives the smallest N that is stable).
SubcyclingReport plan_subcycling(const SubcyclingInput& in);

}  // namespace softsand::coupling
