#pragma once
// Validation scenes of the coupling, for ctest (coarse) and `softsand verify` (studies).
// Every function builds its own scene, runs it and returns numbers; none prints.
#include <string>
#include <vector>

#include "coupling/solid_fraction.hpp"
#include "lbm/collision.hpp"

namespace softsand::coupling {

// Dimensionless drag K = F / (6 pi mu a U) of a simple cubic array of spheres in Stokes
// flow at solid fraction c: Zick & Homsy (1982, J. Fluid Mech. 115 13) Table 2, with U the
// superficial velocity and F the drag per sphere under a mean pressure gradient G
// (F = G L^3). For c <= 0.125 the Hasimoto / Sangani & Acrivos (1982) series agrees with
// the table to 0.1%; between table points ln K is interpolated linearly in c.
double zick_homsy_drag(double c);

struct DragCase {
  double cells_per_diameter = 8;  // 2a / dx (the period L is rounded to whole cells and a
                                  // adjusted so that c is exact)
  double solid_fraction = 0.125;  // c = (4/3) pi a^3 / L^3
  lbm::CollisionKind collision = lbm::CollisionKind::trt;
  double tau = 1.0;
  Weighting weighting = Weighting::noble_torczynski;
  double tolerance = 1e-5;        // steady: relative change of F over check_every steps
  int check_every = 200;
  int max_steps = 40000;
};

struct DragResult {
  DragCase input;
  int period = 0;          // L, cells
  double radius = 0;       // a, cells
  double K = 0, K_ref = 0, error = 0;  // error = K/K_ref - 1
  double reynolds = 0;     // U 2a / nu
  int steps = 0;
  double seconds = 0;      // wall time
  bool converged = false;
};

// A fixed sphere in a periodic cube driven by a body force on the fluid (equivalent to a
// pressure gradient; the measured force is g V_fluid, so K = F / ((1 - c) 6 pi mu a U)).
DragResult drag_simple_cubic(const DragCase& c);

// The study for `softsand verify`: resolutions x solid fractions (defaults 6, 8, 12, 16
// cells per diameter and c = 0.064, 0.125, 0.216, 0.343), with a text table.
struct DragStudy {
  std::vector<DragResult> rows;
  std::string text;
};
DragStudy drag_study(std::vector<double> cells_per_diameter = {6, 8, 12, 16},
                     std::vector<double> solid_fractions = {0.064, 0.125, 0.216, 0.343},
                     lbm::CollisionKind collision = lbm::CollisionKind::trt);

}  // namespace softsand::coupling
