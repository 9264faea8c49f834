#include "coupling/subcycling.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace softsand::coupling {

SubcyclingReport plan_subcycling(const SubcyclingInput& in) {
  if (!(in.dt_lbm > 0) || !(in.dt_dem_recommended > 0) || !(in.dx > 0) || !(in.mean_diameter > 0))
    throw InputError("coupling: sub-cycling needs positive dt_lbm, DEM time step, dx and mean diameter");
  if (in.substeps < 0) throw InputError("coupling: dem_substeps must be >= 1 (or 0: choose)");
  SubcyclingReport r;
  r.dt_lbm = in.dt_lbm;
  r.ratio = in.dt_lbm / in.dt_dem_recommended;
  const int chosen = std::max(1, int(std::ceil(r.ratio * (1 - 1e-12))));
  r.substeps = in.substeps > 0 ? in.substeps : chosen;
  r.dt_dem = in.dt_lbm / r.substeps;
  r.cells_per_diameter = in.mean_diameter / in.dx;
  r.cells_per_min_diameter = (in.min_diameter > 0 ? in.min_diameter : in.mean_diameter) / in.dx;
  r.under_resolved = r.cells_per_diameter < 6.0;
  std::ostringstream t;
  t.precision(4);
  t << "coupling: LBM dt = " << in.dt_lbm << " s, DEM dt (recommended) = " << in.dt_dem_recommended
    << " s, ratio " << r.ratio << "\n";
  t << "coupling: " << r.substeps << " DEM step(s) per LBM step"
    << (in.substeps > 0 ? " (from the case)" : " (chosen)") << ", DEM dt used = " << r.dt_dem << " s\n";
  t << "coupling: " << r.cells_per_diameter << " cells per mean diameter, " << r.cells_per_min_diameter
    << " per smallest\n";
  if (r.under_resolved)
    t << "warning: fewer than 6 cells per particle diameter: drag errors exceed ~5-10% "
         "(see the PSM drag study); refine dx\n";
  if (in.dt_dem_limit > 0 && r.dt_dem > in.dt_dem_limit) {
    const int need = int(std::ceil(in.dt_lbm / in.dt_dem_limit));
    std::ostringstream m;
    m << "coupling: " << r.substeps << " DEM step(s) per LBM step give a DEM dt of " << r.dt_dem
      << " s, above the DEM stability limit " << in.dt_dem_limit << " s; use dem_substeps >= " << need
      << " (or 0 to choose " << chosen << ")";
    throw InputError(m.str());
  }
  if (r.dt_dem > in.dt_dem_recommended * (1 + 1e-12))
    t << "warning: DEM dt above the recommended value (stable, below the limit)\n";
  r.text = t.str();
  return r;
}

}  // namespace softsand::coupling
