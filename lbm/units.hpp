#pragma once
// SI <-> lattice units for the LBM. The lattice has dx = dt = 1 and reference density 1;
// the conversion is fixed by the SI cell size dx (m), time step dt (s), kinematic
// viscosity nu (m^2/s) and density rho (kg/m^3):
//   velocity  u_lat = u dt/dx              pressure  p = (rho_lat - 1) c_s^2 rho dx^2/dt^2
//   nu_lat = nu dt/dx^2, tau = 3 nu_lat + 1/2
//   force density F_lat = F dt^2/(rho dx)  (N/m^3), acceleration g_lat = g dt^2/dx
// Pressures are gauge pressures: p = 0 at rho_lat = 1.
#include "lbm/d3q19.hpp"

namespace softsand::lbm {

class LbmUnits {
 public:
  // Throws InputError naming the parameter if one is not positive and finite.
  static LbmUnits from_dt(double dx, double dt, double nu, double rho);
  // dt chosen so that the relaxation time is tau: dt = (tau - 1/2) dx^2 / (3 nu).
  static LbmUnits from_tau(double dx, double tau, double nu, double rho);

  double dx() const { return dx_; }
  double dt() const { return dt_; }
  double nu() const { return nu_; }
  double rho() const { return rho_; }
  double nu_lattice() const { return nu_ * dt_ / (dx_ * dx_); }
  double tau() const { return 3.0 * nu_lattice() + 0.5; }
  double lattice_speed() const { return dx_ / dt_; }  // m/s per lattice velocity unit

  double velocity_to_lattice(double u) const { return u * dt_ / dx_; }
  double velocity_to_si(double u_lat) const { return u_lat * dx_ / dt_; }
  // Lattice density that represents gauge pressure p (Pa), and back.
  double pressure_to_density(double p) const {
    return 1.0 + p / (rho_ * lattice_speed() * lattice_speed() * cs2);
  }
  double density_to_pressure(double rho_lat) const {
    return (rho_lat - 1.0) * cs2 * rho_ * lattice_speed() * lattice_speed();
  }
  double density_to_si(double rho_lat) const { return rho_lat * rho_; }
  double force_density_to_lattice(double f) const { return f * dt_ * dt_ / (rho_ * dx_); }
  double acceleration_to_lattice(double g) const { return g * dt_ * dt_ / dx_; }
  double time_to_steps(double t) const { return t / dt_; }

 private:
  LbmUnits(double dx, double dt, double nu, double rho) : dx_(dx), dt_(dt), nu_(nu), rho_(rho) {}
  double dx_, dt_, nu_, rho_;
};

}  // namespace softsand::lbm
