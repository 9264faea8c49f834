#pragma once
// Validation scenes of the coupling, for ctest (coarse) and `softsand verify` (studies).
// Every function builds its own scene, runs it and returns numbers; none prints.
#include <string>
#include <vector>

#include "coupling/psm_solid_collision.hpp"
#include "coupling/solid_fraction.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/lattice.hpp"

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
  double trt_lambda = 3.0 / 16.0; // TRT magic parameter
  Weighting weighting = Weighting::noble_torczynski;
  SolidCollision solid_collision = SolidCollision::nonequilibrium_bounce_back;
  double radius_offset = 0;       // cells: the fluid sees a sphere of radius a + offset dx
                                  // (a calibrated hydrodynamic radius); K is still F /
                                  // (6 pi mu a U) with the true a, against K_ZH(c)
  double tolerance = 1e-5;        // steady: relative change of F over check_every steps
  int check_every = 200;
  int max_steps = 40000;
  lbm::Precision precision = lbm::Precision::double_precision;  // population storage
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

// One PSM variant of the variant study: a name and the case fields it changes.
struct PsmVariant {
  std::string name;
  DragCase base;  // cells_per_diameter and solid_fraction are set by the study
};
// The drag of each variant over resolutions x solid fractions: a markdown table per
// variant (signed error and wall time per point) plus the worst |error| at each
// resolution, and every row.
struct PsmVariantStudy {
  std::vector<std::pair<std::string, std::vector<DragResult>>> rows;
  std::string markdown;
};
PsmVariantStudy psm_variant_study(const std::vector<PsmVariant>& variants, std::vector<double> cells_per_diameter,
                                  std::vector<double> solid_fractions);

// The hydrodynamic radius offset (cells) that makes the drag of case c match K_ZH, by
// secant iteration on the offset (a few drag runs); the calibration of
// `radius_offset`, fitted on one configuration and applied to the others.
double fit_radius_offset(DragCase c, double tolerance = 1e-3);

}  // namespace softsand::coupling

namespace softsand::coupling {

// The stiff, extreme case of the paper's fluid-driven fracture: its fluid (water density,
// 0.1 cP) at 6 cells per mean grain diameter with a Hele-Shaw injection pressure of a few
// kPa, in acoustic scaling: dt is chosen so that the Bernoulli speed sqrt(2 dp / rho) sits at a target Mach
// number, which puts tau within ~1e-4 of 1/2. The verdict comes from the LBM stability
// report (lbm/stability.hpp) plus the PSM's own limit: the Noble-Torczynski B(eps, tau)
// goes to 0 in every partially covered cell as tau -> 1/2 (B(0.5) = tau - 1/2 for
// tau - 1/2 << 1), so the grains shrink to their fully covered cells.
struct StiffCaseInput {
  double density = 1000;            // kg/m^3
  double viscosity = 1e-4;          // Pa s (0.1 cP, as the paper states)
  double diameter = 1.15e-3;        // m, mean grain diameter (as read from the paper's grain size distribution)
  double cells_per_diameter = 6;
  double pressure = 3000;           // Pa, inlet gauge pressure
  double mach = 0.1;                // target Mach number of the Bernoulli speed
  lbm::CollisionKind collision = lbm::CollisionKind::regularized;
};

struct StiffCaseReport {
  double dx = 0, dt = 0, tau = 0, lattice_speed = 0;
  double velocity = 0, mach = 0, cell_reynolds = 0, delta_rho_over_rho = 0;
  double b_half = 0;                // B(eps = 0.5, tau)
  bool refused = false;
  double dx_for_stability = 0;      // m: largest dx with Re_cell under the operator's bound
  double viscosity_for_stability = 0;  // Pa s: smallest viscosity that passes at this dx
  std::string text;
};

StiffCaseReport stiff_case(const StiffCaseInput& in = {});

}  // namespace softsand::coupling

namespace softsand::coupling {

struct RandomPack;  // packing.hpp

// Permeability of a fixed pack against Kozeny-Carman k_KC = d^2 n^3 / (180 (1 - n)^2),
// n the porosity. The pack is a jittered FCC (packing.hpp) in a periodic cube driven by a
// body force (equivalent mean pressure gradient G = sum F / V_fluid); k = mu U / G with U
// the superficial velocity. Not a random pack: the Carman constant 180 is for random beds.
struct PermeabilityInput {
  double porosity = 0.4;
  double cells_per_diameter = 8;
  int fcc_cells = 2;      // 4 n^3 spheres
  double tau = 1.0;
  lbm::CollisionKind collision = lbm::CollisionKind::trt;
  SolidCollision solid_collision = SolidCollision::nonequilibrium_bounce_back;
  double radius_offset = 0;  // cells: the fluid sees grains of radius d/2 + offset dx
  int box_cells = 0;         // the period L; 0: the pack's box rounded to whole cells. The
                             // same pack at another resolution: L = 3 d (porosity 0.379)
  int max_steps = 20000;
  Weighting weighting = Weighting::noble_torczynski;
  double trt_lambda = 3.0 / 16.0;
  // A random pack (packing.hpp) instead of the FCC: cells_per_diameter is per mean
  // diameter; the period is the pack's box rounded to whole cells and the whole pack scaled
  // to it (the same geometry at every resolution); porosity, fcc_cells and box_cells are
  // unused, and Kozeny-Carman takes the Sauter mean diameter sum d^3 / sum d^2.
  const RandomPack* pack = nullptr;
  // Steady state: the summed drag changes by less than 1e-5 of itself over 200 steps and,
  // when remaining_tolerance > 0, the change still to come of the superficial velocity U,
  // estimated from the geometric decay of its changes over successive 200-step chunks
  // (|dU| r / (1 - r), r the ratio of the last two changes, required in (0, 1)), is below
  // remaining_tolerance |U| at two successive checks.
  double remaining_tolerance = 0;
};
struct PermeabilityResult {
  int spheres = 0, period = 0;
  double porosity = 0;     // actual (sphere volumes / box)
  double k = 0, k_kc = 0, ratio = 0;  // m^2; ratio = k / k_KC
  // Seepage force: the grains' summed drag along the flow against what drives it. The
  // body force g stands for a mean pressure gradient: over the pore volume n V it is the
  // pressure drop's force g n V; the PSM applies it with weight (1 - B) per cell, so in
  // steady state the drag must balance g sum (1 - B) dx^3 exactly (momentum balance).
  double drag_sum = 0;              // N
  double drag_over_pressure = 0;    // drag_sum / (g n V)
  double drag_over_applied = 0;     // drag_sum / (g sum (1 - B) dx^3)
  double cells_per_diameter = 0;    // actual (mean diameter, after the period's rounding)
  double k_over_d2 = 0;             // k / (mean diameter)^2
  double remaining = 0;             // estimated relative change of U still to come (remaining_tolerance)
  double cells = 0;                 // lattice cells
  int steps = 0;
  double seconds = 0;
  bool converged = false;
};
PermeabilityResult packing_permeability(const PermeabilityInput& in = {});

}  // namespace softsand::coupling

namespace softsand::coupling {

// A sphere settling in a closed box, the experiment of ten Cate et al. (2002, Phys. Fluids
// 14 4012): sphere d = 15 mm, density 1120 kg/m^3, box 100 x 100 x 160 mm, released with a
// gap of 120 mm (8 d) between its bottom and the floor, in one of four silicone oils E1..E4
// (density, viscosity, terminal speed u_inf in an unbounded fluid): E1 970, 0.373 Pa s,
// 0.038 m/s (Re 1.5); E2 965, 0.212, 0.060 (Re 4.1); E3 962, 0.113, 0.091 (Re 11.6);
// E4 960, 0.058, 0.128 (Re 32). In the box the sphere never reaches u_inf (wall effect):
// the reference is the measured trajectory (apps/studies/ten_cate_reference.hpp, digitised
// from the paper's Fig. 5), its largest speed u_box and the whole speed and gap curves.
// Box faces are no-slip; buoyancy enters as the reduced gravity (1 - rho_f/rho_s) g on the
// sphere (the fluid carries no hydrostatic gradient). The run stops when the gap is half a
// diameter (no lubrication model, no DEM walls needed before that).
struct SettlingInput {
  int fluid = 2;                  // 1..4
  double cells_per_diameter = 8;
  double mach = 0.08;             // lattice speed of u_inf / c_s
  lbm::CollisionKind collision = lbm::CollisionKind::trt;
  SolidCollision solid_collision = SolidCollision::nonequilibrium_bounce_back;
  lbm::Precision precision = lbm::Precision::double_precision;  // population storage
};
struct SettlingResult {
  double u_terminal = 0;       // m/s, the largest settling speed
  double u_reference = 0;      // m/s, u_box: the largest measured speed in the box
  double u_infinity = 0;       // m/s, ten Cate's u_inf (unbounded fluid)
  double error = 0;            // u_terminal / u_box - 1
  double error_infinity = 0;   // u_terminal / u_inf - 1
  double speed_rms = 0;        // RMS over the measured points of (u(t) - u_exp(t)) / u_box
  double gap_rms = 0;          // RMS over the measured points of (h(t) - h_exp(t)) / d
  double compared_until = 0;   // s: measured points up to the run's end are compared
  int compared_points = 0;     // speed points compared
  double tau = 0, dt = 0;
  int steps = 0;
  double seconds = 0;
  std::vector<double> time, height, speed;  // trajectory (s, m of the centre above the bottom, m/s)
};
SettlingResult settling_ten_cate(const SettlingInput& in = {});

}  // namespace softsand::coupling
