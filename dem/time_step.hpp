#pragma once
// Time-step estimates for the contact law (its normal slot's stiffness, damping and contact
// time; the formulas below are the Hertz ones, the default) and the explicit (velocity
// Verlet = central difference) integrator.
//
// * Rayleigh time t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = Y/(2(1+nu)), R the
//   smallest radius (the usual DEM yardstick; LIGGGHTS warns above 0.2-0.3 t_R).
// * Hertz contact time of a collision at speed v: t_c = 2.943 delta_max / v with
//   delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5).
// * Stability limit of the damped multi-contact system. The central-difference limit of a
//   damped oscillator is dt < (2/omega) (sqrt(1 + zeta^2) - zeta). For a particle with z
//   contacts of tangent stiffness k the largest eigenvalue is bounded (Gershgorin) by
//   omega^2 = 2 z k / m. Two branches are evaluated at a typical overlap delta:
//     normal:     k = Sn = 2 Y* sqrt(R* delta),  zeta = sqrt(5/6) |beta|
//     tangential: k = St = 8 G* sqrt(R* delta), with the rolling coupling the effective
//                 inverse mass is (1 + m R^2/I)/m = 3.5/m, zeta = sqrt(3.5) sqrt(5/6) |beta|
//   and the smaller limit is taken. Strong damping (e = 0.055: zeta_t = 1.16) lowers the
//   limit by a factor 0.37, which is why "20% of t_R" fails for the paper's material in a
//   dense pack. With z = 5, delta = 1% of the mean radius and the paper's material this
//   gives a limit of 0.16 t_R (LIGGGHTS measured: stable at 0.13, slow energy gain at 0.15,
//   blow-up at 0.21 t_R) and for e = 0.5 0.30 t_R (measured stable at 0.21-0.31 t_R).
//   The recommendation is safety (0.7) x limit, and at most t_c/20 at the impact speed.
#include "core/types.hpp"
#include "dem/contact_law.hpp"
#include "dem/material.hpp"

#include <string>

namespace softsand::dem {

class DemSystem;

Real rayleigh_time(Real radius, Real density, Real young, Real poisson);
// hertz_max_overlap(), hertz_contact_time(): dem/contact/normal_hertz.hpp.
// (2/omega)(sqrt(1+zeta^2) - zeta)
Real damped_central_difference_limit(Real omega, Real zeta);

struct TimeStepOptions {
  Real coordination = 6.0;     // expected contacts per particle (dense pack: 5-6)
  Real overlap_ratio = 0.01;   // expected typical overlap / mean radius
  Real impact_speed = 0.1;     // largest expected collision speed, m/s
  Real safety = 0.7;           // recommended = safety x stability limit
  ContactLaw contact;          // whose stiffness and damping (recommend_time_step(system) takes the system's)
};

struct TimeStepReport {
  Real rayleigh = 0;          // s, of the smallest particle
  Real contact_time = 0;      // s, contact time of the normal law at the impact speed (smallest pair)
  Real limit_normal = 0;      // s
  Real limit_tangential = 0;  // s
  Real limit = 0;             // s, min of the two branches
  Real recommended = 0;       // s
  // What the limit assumes (for messages): contacts per grain, typical overlap / mean radius,
  // damping ratios of the normal and tangential-rotational branches, the normal law.
  Real coordination = 0, overlap_ratio = 0, zeta_normal = 0, zeta_tangential = 0;
  std::string normal_law;
  std::string text;           // human-readable breakdown (for a program's report of the setup)
};

// From the material table and the radius range (every particle type is considered).
TimeStepReport recommend_time_step(const MaterialTable& materials, Real r_min, Real r_mean,
                                   const TimeStepOptions& opt = {});
// From a system: radii from its particles; if it has contacts, the measured mean
// coordination (at least opt.coordination is not assumed then) and mean overlap are used.
TimeStepReport recommend_time_step(const DemSystem& system, const TimeStepOptions& opt = {});

// The stability limit of the pack as it is now (the same damped multi-contact limit as
// above, but per particle from its actual contacts instead of an assumed z and overlap):
// for particle i with touching contacts c (grains and walls), Gershgorin on M^-1/2 K M^-1/2,
//   omega_n^2 = sum_c Sn_c (1/m_i + 1/sqrt(m_i m_c)),  Sn_c = 2 Y* sqrt(R* delta_c) (the
//   normal slot's tangent stiffness; linear: kn)
//   omega_t^2 = 3.5 sum_c St_c (1/m_i + 1/sqrt(m_i m_c)), St_c = (4 G*/Y*) Sn_c
// (a wall has no 1/sqrt(m_i m_c) term), the damping ratio of i's most damped contact, and
// the limit is the smallest over particles of both branches. SJKR cohesion lowers the
// stiffness (-2 pi R* Ch), so leaving it out errs on the safe side. Deterministic: exact
// minima over fixed blocks, the same value at any thread count. Infinite without contacts.
struct ContactStepLimit {
  Real limit = 0;             // s
  Real limit_normal = 0;      // s
  Real limit_tangential = 0;  // s
  Index contacts = 0;         // touching grain-grain and grain-wall contacts
};
ContactStepLimit contact_stability_limit(const DemSystem& system);

// A time step taken from the pack itself (as Yade's GlobalStiffnessTimeStepper): every
// `every` steps (of the system's step count, so a restart keeps the schedule) the step is
// set to safety x contact_stability_limit(), at most max_growth x the previous step and at
// most dt_max (without contacts the limit is infinite: dt_max then holds, e.g. the Hertz
// contact time at the impact speed / 20). A falling limit is followed at once. The state
// is the system's dt (checkpointed with it) and the step count.
struct AdaptiveStepOptions {
  Index every = 50;        // steps between updates
  Real safety = 0.7;       // dt = safety x limit
  Real max_growth = 1.1;   // dt grows at most by this factor per update
  Real dt_max = 0;         // s (> 0)
};

class AdaptiveTimeStep {
 public:
  explicit AdaptiveTimeStep(const AdaptiveStepOptions& opt);
  // Call after each step; updates the system's dt when the step count is a multiple of
  // `every`. Returns true if it changed the dt.
  bool after_step(DemSystem& system);
  // The next dt for a current dt and a measured limit (the rule above, on its own).
  Real next_dt(Real current, Real limit) const;
  const AdaptiveStepOptions& options() const { return opt_; }

 private:
  AdaptiveStepOptions opt_;
};

// A dt above the stability limit: refused (InputError), or only warned about for a user who
// has measured the scene's stability (as LIGGGHTS' check/timestep/gran warns).
enum class StepLimitPolicy { refuse, warn };
// Refuses (InputError, policy refuse) or warns about a dt above the stability limit, saying
// what the limit assumes; returns a warning text (empty if none) when dt is above the limit
// (policy warn), above the recommended value or above t_c/20.
std::string check_time_step(Real dt, const TimeStepReport& report, StepLimitPolicy policy = StepLimitPolicy::refuse);

}  // namespace softsand::dem
