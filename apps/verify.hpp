#pragma once
// `softsand verify [--quick] [--out DIR] [--only NAME]`: the verification suite.
//
// Benchmarks against analytic references, each over several time steps or resolutions,
// with the error, the wall time and the steps per second of every run, and the observed
// order of convergence (least-squares slope of log error against log h, h = dt or 1/N):
//   hertz_impact    two undamped spheres, normal impact at 0.2 m/s: contact time, maximum
//                   overlap and restitution against Hertz; error = the largest of the three
//                   relative errors; expected order 2 (velocity Verlet). A model check of
//                   the damped restitution against the input e is reported alongside.
//   cohesive_pair   two cohesive spheres at rest settle where Hertz = Ch A; reference: the
//                   root of that equation. The static balance does not depend on dt, so no
//                   order is expected (the error is the settling residual).
//   poiseuille_bgk  body-force Poiseuille channel, BGK tau = 0.9, over H; expected order 2.
//   poiseuille_trt  the same with TRT Lambda = 3/16: exact to round-off, no order fitted.
//   taylor_green    2-D Taylor-Green decay rate (BGK tau = 0.8) over N; expected order 2.
// Coupled LBM-DEM studies (apps/studies/verify_coupled.hpp; --only coupled selects them all):
//   coupled_drag    drag K on a fixed sphere in a periodic simple cubic array in Stokes flow
//                   (PSM Noble-Torczynski, TRT tau = 1) against Zick & Homsy (1982), one
//                   benchmark per solid fraction c = 0.064 (full only), 0.125, 0.216, 0.343
//                   over 6, 8, 12, 16 cells per diameter (quick: 6, 8); error = |K/K_ZH - 1|,
//                   the signed value alongside. Pass: the finest run within max_error.
//   coupled_permeability  a fixed jittered-FCC pack at porosity 0.4 against Kozeny-Carman
//                   over 8, 12, 16 cells per diameter (quick: 8); error = |k/k_KC - 1|.
//   coupled_pack_<variant>  a random DEM pack of the paper's sand (72 grains, porosity 0.4)
//                   for the PSM variants sc1 (default), sc3, sc3_lambda12, beps: permeability
//                   at 6, 8, 12 cells per mean diameter against the same pack at 24, with
//                   Kozeny-Carman and the seepage force balance (quick: sc1 at 6 against 12).
//   coupled_settling  ten Cate et al. (2002) settling sphere, terminal speed against the
//                   measured one: fluid E2 over 6, 8, 12 cells per diameter, E1, E3 and E4
//                   at 8 (quick: E2 at 6); pass: |error| of the finest run below 10%.
//   coupled_stiff   the paper's 0.1 cP fluid at 6 cells per diameter with a Hele-Shaw inlet
//                   pressure of 3 kPa (regularized and TRT): passes when it is refused with
//                   a reason and the resolution/viscosity that would be needed; an accepted
//                   unstable setup fails.
// Stability envelope (--only stability, stability_dem, stability_lbm): DEM pair impacts and
// a small dense cohesive pack over Young 1e6..1e10 Pa, Ch 0..3e7 Pa, e 0.01..1,
// dt 0.05..1 t_R and the automatic dt, impact speeds 0.1..10 m/s; LBM 3-D Taylor-Green
// over tau 0.5 + 1e-5 .. 2, Mach 0.05 .. 0.3, BGK/TRT/regularized. Each run is "stable"
// (finite, energy bounded) or "stopped" (InstabilityError: exit code 3; InputError:
// exit code 2) with the cause. A run that is finite and not stopped but wrong (energy
// gained, or far from its converged reference) is a silent failure and is listed loudly.
//
// Outputs in DIR (default runs/verify): <benchmark>.csv and <benchmark>.png (error against
// wall time, log axes), stability.csv, verify.json, summary.md (the tables in Markdown).
// Return value: 0 if every benchmark meets its expected order and no silent failure was
// found, 1 otherwise (the tables are written in both cases).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/lattice.hpp"

namespace softsand::app {

int run_verify(const Options& o, int threads);

namespace verify {

struct RunResult {
  double h = 0;           // dt (s) or resolution (cells)
  double error = 0;       // relative error against the reference
  double wall_s = 0;      // wall time of the run, s
  double steps = 0;       // time steps taken
  std::vector<std::pair<std::string, double>> extra;  // components (e.g. contact time error)
};

struct Benchmark {
  std::string name;
  std::string reference;            // what the error is measured against
  std::string parameter;            // "dt" or "resolution"
  std::optional<double> expected_order;
  std::optional<double> observed_order;
  std::string note;                 // e.g. "exact to round-off"
  std::optional<double> max_error;  // pass criterion on the error of the finest (last) run
  std::vector<std::string> show;    // keys of RunResult::extra shown in summary.md too
  std::vector<RunResult> runs;
};

// True when the observed order meets the expected one (within 30%) and the last run's
// error is within max_error (each only when set).
bool benchmark_ok(const Benchmark& b);
bool order_ok(const Benchmark& b);  // the order part alone

// Least-squares slope of log(error) against log(h_eff), h_eff = h for dt and 1/h for a
// resolution; nullopt with fewer than two errors above `floor`.
std::optional<double> observed_order(const std::vector<RunResult>& runs, bool resolution, double floor = 1e-12);

Benchmark hertz_impact(bool quick);
Benchmark cohesive_pair(bool quick);
// The fluid studies take the population storage (softsand verify --fluid-precision).
Benchmark poiseuille(bool trt, bool quick, lbm::Precision precision = lbm::Precision::double_precision);
Benchmark taylor_green(bool quick, lbm::Precision precision = lbm::Precision::double_precision);

struct StabilityCase {
  std::string name;        // e.g. "dem pair Y=1e+08 e=0.5 Ch=0 v=10 dt=0.2tR"
  std::string outcome;     // "stable" or "stopped"
  std::string cause;       // watchdog / refusal text, or a short summary when stable
  int exit_code = 0;       // 0 stable, 3 InstabilityError, 2 InputError
  std::string pre_check;   // "ok", "warning", "refused" (check_time_step / assess_stability)
  double energy_gain = 0;  // (max H - H0) / energy scale (DEM) or E_max/E0 - 1 (LBM)
  double accuracy = 0;     // DEM pair: relative deviation from the fine-dt reference
  bool silent_failure = false;  // not stopped, but wrong (blow-up, ejection, energy gain, unseen overlap)
  bool inaccurate = false;      // finite and bounded, but > 10% off the fine-dt reference
  std::string silent_reason;
  std::vector<std::pair<std::string, double>> params;
};

// DEM: scene "pair" or "pack"; dt_fraction <= 0 means the automatic time step.
StabilityCase dem_case(const std::string& scene, double young, double restitution, double ch, double speed,
                       double dt_fraction, bool quick);
// LBM: 3-D Taylor-Green, 24^3 for 2000 steps (quick: 16^3, 500 steps), watchdog every 50 steps.
StabilityCase lbm_case(lbm::CollisionKind kind, double tau, double mach, bool quick);

std::vector<StabilityCase> stability_dem(bool quick);
std::vector<StabilityCase> stability_lbm(bool quick);

// --- coupled studies (verify_coupled_studies.cpp) -----------------------------------------

// Drag on a simple cubic array: one benchmark per solid fraction (name coupled_drag_c<c>),
// h = cells per diameter; extra: signed_error, K, K_ref, period_cells, reynolds, converged.
// A run that does not reach a steady force has error NaN (null in verify.json) and fails.
std::vector<Benchmark> coupled_drag(bool quick, lbm::Precision precision = lbm::Precision::double_precision);
// Permeability against Kozeny-Carman; h = cells per diameter; extra: ratio (k/k_KC),
// porosity, spheres, period_cells, converged.
Benchmark coupled_permeability(bool quick);
// Permeability of a random DEM pack of the paper's sand at porosity 0.4 for each PSM variant
// (benchmarks coupled_pack_<variant>; those `selected` accepts): 24, 12, 8, 6 cells per mean
// diameter, error against the 24-cell run (quick: the default variant at 12 and 6 cells).
std::vector<std::string> coupled_pack_names();
std::vector<Benchmark> coupled_pack(bool quick, const std::function<bool(const std::string&)>& selected);

struct SettlingRun {
  double cells_per_diameter = 0;
  std::vector<double> time, height, speed;  // trajectory (s, m above the bottom, m/s)
};
struct SettlingStudy {
  Benchmark bench;                  // name coupled_settling_E<fluid>; extra: signed_error,
                                    // u_terminal, u_reference (u_box), u_infinity,
                                    // error_u_inf, speed_rms, gap_rms, tau, dt
  std::vector<SettlingRun> trajectories;
  int fluid = 0;                    // 1..4: the measured curve drawn with the runs
};
// ten Cate et al. (2002): one study per fluid.
std::vector<SettlingStudy> coupled_settling(bool quick, lbm::Precision precision = lbm::Precision::double_precision);

struct StiffVerdict {
  std::string collision;
  double pressure = 0, viscosity = 0, cells_per_diameter = 0;
  double tau = 0, mach = 0, cell_reynolds = 0;
  bool refused = false;
  double dx_for_stability = 0, cells_per_diameter_for_stability = 0, viscosity_for_stability = 0;
  std::string reason;               // the refusal (first error issue) or "accepted"
  std::string text;                 // the full report of coupling::stiff_case
  bool ok = false;                  // refused with a reason (an accepted unstable setup fails)
  double wall_s = 0;
};
std::vector<StiffVerdict> coupled_stiff();

}  // namespace verify
}  // namespace softsand::app
