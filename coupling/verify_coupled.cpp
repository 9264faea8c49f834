#include "coupling/verify_coupled.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "coupling/coupled_system.hpp"

namespace softsand::coupling {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double pi = std::numbers::pi;

// Zick & Homsy (1982) Table 2, simple cubic array.
constexpr double zh_c[] = {0.0, 0.027, 0.064, 0.125, 0.216, 0.343, 0.450, 0.5236};
constexpr double zh_k[] = {1.0, 2.008, 2.810, 4.292, 7.442, 15.40, 28.10, 42.14};

double hasimoto(double c) {
  const double c13 = std::cbrt(c);
  return 1.0 / (1 - 1.7601 * c13 + c - 1.5593 * c * c + 3.9799 * std::pow(c, 8.0 / 3) -
                3.0734 * std::pow(c, 10.0 / 3));
}
}  // namespace

double zick_homsy_drag(double c) {
  if (!(c > 0) || c > zh_c[7]) return NAN;
  if (c <= 0.125) return hasimoto(c);
  for (int i = 3; i < 7; ++i)
    if (c <= zh_c[i + 1]) {
      const double t = (c - zh_c[i]) / (zh_c[i + 1] - zh_c[i]);
      return std::exp((1 - t) * std::log(zh_k[i]) + t * std::log(zh_k[i + 1]));
    }
  return zh_k[7];
}

DragResult drag_simple_cubic(const DragCase& in) {
  const auto t0 = Clock::now();
  DragResult r;
  r.input = in;
  const double a_over_L = std::cbrt(3 * in.solid_fraction / (4 * pi));
  r.period = std::max(3, int(std::lround(0.5 * in.cells_per_diameter / a_over_L)));
  r.radius = a_over_L * r.period;
  r.K_ref = zick_homsy_drag(in.solid_fraction);
  const int L = r.period;

  const double dx = 1e-4, nu = 1e-6, rho = 1000;
  const lbm::LbmUnits units = lbm::LbmUnits::from_tau(dx, in.tau, nu, rho);
  const double nu_lat = units.nu_lattice();
  // body force for a superficial lattice speed of about 1e-4 (Stokes: Re ~ 1e-3)
  const double g_lat = 1e-4 * 6 * pi * nu_lat * r.radius * r.K_ref / double(L * L * L);
  const double g_si = g_lat * rho * dx / (units.dt() * units.dt());

  dem::Domain dom;
  dom.lo = Vec3::Zero();
  dom.hi = Vec3::Constant(L * dx);
  dom.periodic = {true, true, true};
  dem::DemSettings ds;
  dem::DemSystem dem(dom, dem::MaterialTable{}, ds);
  dem.add_particle(-1, 0, Vec3::Constant(0.5 * L * dx), r.radius * dx);

  CouplingOptions opt;
  opt.freeze_particles = true;
  opt.weighting = in.weighting;
  opt.body_force = {g_si, 0, 0};
  lbm::CollisionParams cp;
  cp.kind = in.collision;
  cp.tau = in.tau;
  CoupledSystem sys(std::move(dem), {L, L, L}, units, cp, opt);
  sys.lattice().set_equilibrium(1.0, {0, 0, 0});

  double prev = 0;
  for (r.steps = 0; r.steps < in.max_steps;) {
    sys.run(in.check_every, in.check_every);
    r.steps += in.check_every;
    const double F = sys.hydro_force()[0].x();
    if (prev != 0 && std::abs(F - prev) <= in.tolerance * std::abs(F)) {
      r.converged = true;
      break;
    }
    prev = F;
  }
  const double F = sys.hydro_force()[0].x();
  const auto u = sys.velocity();
  const auto eps = sys.solid_fraction();
  double flux = 0;
  for (std::size_t c = 0; c < u.size(); ++c) flux += (1 - eps[c]) * u[c][0];
  const double U = flux / double(u.size());  // superficial velocity, m/s
  const double a = r.radius * dx, mu = rho * nu;
  r.K = F / ((1 - in.solid_fraction) * 6 * pi * mu * a * U);
  r.error = r.K / r.K_ref - 1;
  r.reynolds = U * 2 * a / nu;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

DragStudy drag_study(std::vector<double> cpd, std::vector<double> cs, lbm::CollisionKind collision) {
  DragStudy s;
  std::ostringstream t;
  t << "Drag on a simple cubic array (Stokes), PSM Noble-Torczynski, " << lbm::to_string(collision)
    << ", tau = 1; reference Zick & Homsy (1982)\n";
  t << " d/dx      c     L       a        K    K_ref   error%   steps   wall_s\n";
  char line[160];
  for (double c : cs)
    for (double d : cpd) {
      DragCase dc;
      dc.cells_per_diameter = d;
      dc.solid_fraction = c;
      dc.collision = collision;
      const DragResult r = drag_simple_cubic(dc);
      s.rows.push_back(r);
      std::snprintf(line, sizeof line, "%5.1f %6.3f %5d %7.3f %8.3f %8.3f %8.2f %7d %8.2f%s\n", d, c, r.period,
                    r.radius, r.K, r.K_ref, 100 * r.error, r.steps, r.seconds, r.converged ? "" : " (not converged)");
      t << line;
    }
  s.text = t.str();
  return s;
}

}  // namespace softsand::coupling
