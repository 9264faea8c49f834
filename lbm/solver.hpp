#pragma once
// The runtime face of the LBM: a Lattice plus the collision operator a case selected
// (built from lbm/collision_table.hpp),
// the body force, and the watchdog. One std::visit per step picks the compiled kernel
// (no virtual call per cell). Code that needs its own operator (the coupling's partially
// saturated cells) calls lbm::step(lattice, its_op, its_force) from stream_collide.hpp
// directly on the same Lattice.
#include <array>
#include <optional>
#include <string>
#include <variant>

#include "core/error.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/lattice.hpp"

namespace softsand::lbm {

struct WatchdogParams {
  Index interval = 100;                // steps between checks (<= the output interval)
  double max_density_deviation = 0.5;  // |rho - 1| above this is a runaway
  double max_speed = 0.4;              // |u| (lattice) above this is a runaway (Ma ~ 0.7)
};

// Result of a watchdog scan: the first bad fluid cell in index order (deterministic).
struct WatchdogReport {
  bool ok = true;
  Index step = 0;
  int i = -1, j = -1, k = -1;
  double rho = 1, speed = 0;
  std::string message;  // empty when ok
  // An operator that would avoid this blow-up, when changing the operator is the remedy
  // (the message names it too); a program adds how its input selects it.
  std::optional<CollisionKind> suggested_collision;
};

// What the watchdog throws: an InstabilityError that keeps its report.
class WatchdogError : public InstabilityError {
 public:
  explicit WatchdogError(WatchdogReport report) : InstabilityError(report.message), report_(std::move(report)) {}
  const WatchdogReport& report() const { return report_; }

 private:
  WatchdogReport report_;
};

class Solver {
 public:
  // Throws InputError for tau <= 1/2 or an invalid TRT Lambda.
  Solver(Lattice& lattice, CollisionParams collision, std::array<double, 3> body_force = {0, 0, 0},
         WatchdogParams watchdog = {});

  // Runs `steps` steps, scanning every watchdog.interval steps and after the last one;
  // throws WatchdogError (cell, step, likely cause) on a bad scan.
  void run(Index steps);
  void step();                    // one step, no scan
  WatchdogReport scan() const;    // the watchdog scan of the current state
  void check() const;             // scan() and throw WatchdogError if not ok

  Index steps_done() const { return steps_; }
  void set_steps_done(Index s) { steps_ = s; }  // after restoring a checkpoint
  const CollisionParams& collision() const { return params_; }
  const std::array<double, 3>& body_force() const { return force_; }
  void set_body_force(std::array<double, 3> f) { force_ = f; }
  Lattice& lattice() { return lat_; }
  const Lattice& lattice() const { return lat_; }

 private:
  Lattice& lat_;
  CollisionParams params_;
  AnyCollision op_;
  std::array<double, 3> force_;
  WatchdogParams watchdog_;
  Index steps_ = 0;
};

}  // namespace softsand::lbm
