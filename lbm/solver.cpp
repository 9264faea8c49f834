#include "lbm/solver.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "lbm/stream_collide.hpp"

namespace softsand::lbm {

Solver::Solver(Lattice& lattice, CollisionParams collision, std::array<double, 3> body_force,
               WatchdogParams watchdog)
    : lat_(lattice), params_(collision), op_(make_collision(collision)), force_(body_force),
      watchdog_(watchdog) {
  if (watchdog_.interval < 1) watchdog_.interval = 1;
}

void Solver::step() {
  const bool forced = force_[0] != 0 || force_[1] != 0 || force_[2] != 0;
  std::visit(
      [&](const auto& op) {
        if (forced) lbm::step(lat_, op, UniformForce{force_[0], force_[1], force_[2]});
        else lbm::step(lat_, op, NoForce{});
      },
      op_);
  ++steps_;
}

void Solver::run(Index steps) {
  for (Index s = 0; s < steps; ++s) {
    step();
    if (steps_ % watchdog_.interval == 0 || s + 1 == steps) check();
  }
}

WatchdogReport Solver::scan() const {
  const std::vector<Run>& runs = lat_.runs();
  std::vector<Index> first_bad(runs.size(), -1);
  const double dmax = watchdog_.max_density_deviation, u2max = watchdog_.max_speed * watchdog_.max_speed;
  const double Fx = force_[0], Fy = force_[1], Fz = force_[2];
  lat_.with_storage([&](auto tag) {
    const ConstSlotsOf<typename decltype(tag)::type> f = lat_.post_collision<typename decltype(tag)::type>();
    parallel_for(
        runs.size(),
        [&](std::size_t r) {
          for (Index n = runs[r].begin; n < runs[r].end; ++n) {
            double c[Q];
            for (int q = 0; q < Q; ++q) c[q] = f(q, n);
            double rho, ux, uy, uz;
            moments(c, -Fx, -Fy, -Fz, rho, ux, uy, uz);
            const double u2 = ux * ux + uy * uy + uz * uz;
            // Written so that NaN fails every test.
            if (!(std::abs(rho - 1.0) <= dmax) || !(u2 <= u2max)) {
              first_bad[r] = n;
              return;
            }
          }
        },
        64);
  });
  WatchdogReport rep;
  rep.step = steps_;
  Index bad = -1;
  for (Index b : first_bad)
    if (b >= 0) {
      bad = b;
      break;
    }
  if (bad < 0) return rep;
  rep.ok = false;
  const auto ijk = lat_.coords(bad);
  rep.i = ijk[0];
  rep.j = ijk[1];
  rep.k = ijk[2];
  double c[Q];
  for (int q = 0; q < Q; ++q) c[q] = lat_.population(q, bad);
  double ux, uy, uz;
  moments(c, -Fx, -Fy, -Fz, rep.rho, ux, uy, uz);
  rep.speed = std::sqrt(ux * ux + uy * uy + uz * uz);
  const bool finite = std::isfinite(rep.rho) && std::isfinite(rep.speed);
  std::ostringstream m;
  m << "LBM instability at step " << steps_ << ", cell (" << rep.i << ", " << rep.j << ", "
    << rep.k << "): ";
  if (finite) m << "density " << rep.rho << ", speed " << rep.speed << " (lattice units, Mach "
                << rep.speed / std::sqrt(cs2) << ")";
  else m << "non-finite density or velocity";
  m << ". Likely cause: ";
  const double nu = (params_.tau - 0.5) / 3.0;
  if (params_.tau - 0.5 < 0.01 && !collision_info(params_.kind).damps_ghost_modes) {
    m << "tau = " << params_.tau << " is close to 1/2 (lattice viscosity " << nu << ") and the "
      << to_string(params_.kind)
      << " operator does not damp its ghost modes there; use the " << ghost_damping_collision().name
      << " operator, a larger tau (larger dt at fixed dx, or coarser dx), or a lower driving pressure";
    rep.suggested_collision = ghost_damping_collision().kind;
  } else if (finite && rep.speed < 0.01 * std::sqrt(cs2) * std::abs(rep.rho - 1.0)) {
    // A density wave of amplitude d rho carries a speed of about c_s d rho: a density this far
    // off with the fluid nearly at rest is no wave and no under-resolved flow, but mass
    // piling up or draining in place.
    m << "the density drifted with the fluid nearly at rest there (a wave of that amplitude would move at Mach "
      << std::abs(rep.rho - 1.0) << "): a mass source or sink at this cell, not the flow's resolution (a finer dx "
         "or a larger tau will not cure it); look at what borders the cell: a boundary, or the grains that "
         "cover it in a coupled run";
  } else if (finite && rep.speed > 0.3) {
    m << "the flow reached Mach " << rep.speed / std::sqrt(cs2)
      << " (> 0.5 is not representable); reduce the time step dt (velocity in lattice units"
         " scales with dt/dx) or the driving pressure/force";
  } else {
    m << "under-resolved flow (tau = " << params_.tau << ", lattice viscosity " << nu
      << "): the cell Reynolds number is too high; refine dx, increase tau";
    if (!collision_info(params_.kind).damps_ghost_modes) {
      m << ", or use the " << ghost_damping_collision().name << " operator";
      rep.suggested_collision = ghost_damping_collision().kind;
    }
  }
  rep.message = m.str();
  return rep;
}

void Solver::check() const {
  const WatchdogReport rep = scan();
  if (!rep.ok) throw WatchdogError(rep);
}

}  // namespace softsand::lbm
