#pragma once
// `softsand verify [--quick] [--out DIR] [--only NAME]`: the verification suite (issue 8).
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
#include <optional>
#include <string>
#include <vector>

#include "apps/cli.hpp"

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
  std::vector<RunResult> runs;
};

// Least-squares slope of log(error) against log(h_eff), h_eff = h for dt and 1/h for a
// resolution; nullopt with fewer than two errors above `floor`.
std::optional<double> observed_order(const std::vector<RunResult>& runs, bool resolution, double floor = 1e-12);

Benchmark hertz_impact(bool quick);
Benchmark cohesive_pair(bool quick);
Benchmark poiseuille(bool trt, bool quick);
Benchmark taylor_green(bool quick);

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
StabilityCase lbm_case(int kind /* 0 bgk, 1 trt, 2 regularized */, double tau, double mach, bool quick);

std::vector<StabilityCase> stability_dem(bool quick);
std::vector<StabilityCase> stability_lbm(bool quick);

}  // namespace verify
}  // namespace softsand::app
