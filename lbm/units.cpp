#include "lbm/units.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace softsand::lbm {

namespace {
void require_positive(const char* name, double v, const char* unit) {
  if (v > 0 && std::isfinite(v)) return;
  std::ostringstream m;
  m << "fluid parameter " << name << " = " << v << " " << unit << " must be positive and finite";
  throw InputError(m.str());
}
}  // namespace

LbmUnits LbmUnits::from_dt(double dx, double dt, double nu, double rho) {
  require_positive("dx", dx, "m");
  require_positive("dt", dt, "s");
  require_positive("viscosity", nu, "m^2/s");
  require_positive("density", rho, "kg/m^3");
  return LbmUnits(dx, dt, nu, rho);
}

LbmUnits LbmUnits::from_tau(double dx, double tau, double nu, double rho) {
  require_positive("dx", dx, "m");
  require_positive("viscosity", nu, "m^2/s");
  if (!(tau > 0.5) || !std::isfinite(tau)) {
    std::ostringstream m;
    m << "LBM relaxation time tau = " << tau << " must be > 0.5";
    throw InputError(m.str());
  }
  return from_dt(dx, (tau - 0.5) * dx * dx / (3.0 * nu), nu, rho);
}

}  // namespace softsand::lbm
