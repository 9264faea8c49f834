#include "apps/studies/verify_coupled.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "apps/case_words.hpp"
#include "core/error.hpp"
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

namespace {
// What the drag and the permeability studies share: frozen grains in a periodic box, the
// flow driven by the body force g_si along x, the case's PSM variant and operator.
template <class Case>
std::pair<CouplingOptions, lbm::CollisionParams> frozen_flow_settings(const Case& in, double g_si) {
  CouplingOptions opt;
  opt.freeze_particles = true;
  opt.weighting = in.weighting;
  opt.solid_collision = in.solid_collision;
  opt.body_force = {g_si, 0, 0};
  // The drag case carries the population storage (verify --fluid-precision); the
  // permeability case has none and stays in double.
  if constexpr (requires { in.precision; }) opt.precision = in.precision;
  lbm::CollisionParams cp;
  cp.kind = in.collision;
  cp.tau = in.tau;
  cp.trt_lambda = in.trt_lambda;
  return {opt, cp};
}
}  // namespace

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
  dem.add_particle(-1, 0, Vec3::Constant(0.5 * L * dx), (r.radius + in.radius_offset) * dx);

  const auto [opt, cp] = frozen_flow_settings(in, g_si);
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

PsmVariantStudy psm_variant_study(const std::vector<PsmVariant>& variants, std::vector<double> cpd,
                                  std::vector<double> cs) {
  PsmVariantStudy s;
  std::ostringstream t;
  char cell[96];
  for (const PsmVariant& v : variants) {
    t << "\n#### " << v.name << "\n\n| c (K_ZH) |";
    for (double d : cpd) t << ' ' << d << " |";
    t << "\n|---|";
    for (std::size_t k = 0; k < cpd.size(); ++k) t << "---|";
    t << '\n';
    std::vector<DragResult> rows;
    std::vector<double> worst(cpd.size(), 0.0), total(cpd.size(), 0.0);
    for (double c : cs) {
      std::snprintf(cell, sizeof cell, "| %.3f (%.3f) |", c, zick_homsy_drag(c));
      t << cell;
      for (std::size_t k = 0; k < cpd.size(); ++k) {
        DragCase dc = v.base;
        dc.cells_per_diameter = cpd[k];
        dc.solid_fraction = c;
        const DragResult r = drag_simple_cubic(dc);
        rows.push_back(r);
        worst[k] = std::max(worst[k], r.converged ? std::abs(r.error) : INFINITY);
        total[k] += r.seconds;
        std::snprintf(cell, sizeof cell, " %+.1f%% (%.2g s)%s |", 100 * r.error, r.seconds,
                      r.converged ? "" : " not converged");
        t << cell;
      }
      t << '\n';
    }
    t << "| worst abs (total s) |";
    for (std::size_t k = 0; k < cpd.size(); ++k) {
      std::snprintf(cell, sizeof cell, " %.1f%% (%.2g s) |", 100 * worst[k], total[k]);
      t << cell;
    }
    t << '\n';
    s.rows.emplace_back(v.name, std::move(rows));
  }
  s.markdown = t.str();
  return s;
}

double fit_radius_offset(DragCase c, double tolerance) {
  // error(offset) is smooth and increasing: secant from 0 and 0.5 cells
  double x0 = 0, x1 = 0.5;
  c.radius_offset = x0;
  double e0 = drag_simple_cubic(c).error;
  c.radius_offset = x1;
  double e1 = drag_simple_cubic(c).error;
  for (int it = 0; it < 8 && std::abs(e1) > tolerance && e1 != e0; ++it) {
    const double x2 = x1 - e1 * (x1 - x0) / (e1 - e0);
    x0 = x1;
    e0 = e1;
    x1 = x2;
    c.radius_offset = x1;
    e1 = drag_simple_cubic(c).error;
  }
  return x1;
}

}  // namespace softsand::coupling

#include "lbm/stability.hpp"

namespace softsand::coupling {

StiffCaseReport stiff_case(const StiffCaseInput& in) {
  StiffCaseReport r;
  const double nu = in.viscosity / in.density;
  r.dx = in.diameter / in.cells_per_diameter;
  r.velocity = std::sqrt(2 * in.pressure / in.density);
  r.lattice_speed = r.velocity / (in.mach * std::sqrt(lbm::cs2));
  r.dt = r.dx / r.lattice_speed;
  const lbm::LbmUnits units = lbm::LbmUnits::from_dt(r.dx, r.dt, nu, in.density);
  r.tau = units.tau();
  lbm::StabilityInput si;
  si.collision = in.collision;
  si.max_pressure_difference = in.pressure;
  si.pressure_boundaries = true;
  si.extrapolated_velocity = false;
  const lbm::StabilityReport st = lbm::assess_stability(units, si);
  r.mach = st.mach;
  r.cell_reynolds = st.cell_reynolds;
  r.delta_rho_over_rho = st.delta_rho_over_rho;
  r.b_half = psm_weight(0.5, r.tau, Weighting::noble_torczynski);
  r.refused = st.has(lbm::Severity::error) || st.has(lbm::Severity::fatal);
  const double re_max = lbm::max_cell_reynolds(in.collision, r.tau);
  r.dx_for_stability = re_max * nu / r.velocity;
  r.viscosity_for_stability = r.velocity * r.dx / re_max * in.density;
  std::ostringstream t;
  t.precision(4);
  t << "stiff case: rho " << in.density << " kg/m^3, mu " << in.viscosity << " Pa s, d " << in.diameter << " m at "
    << in.cells_per_diameter << " cells per diameter (dx " << r.dx << " m), inlet " << in.pressure << " Pa\n";
  t << "  acoustic scaling at Mach " << in.mach << " of the Bernoulli speed " << r.velocity << " m/s: dt " << r.dt
    << " s, tau - 1/2 = " << r.tau - 0.5 << ", delta rho/rho " << r.delta_rho_over_rho << ", cell Reynolds "
    << r.cell_reynolds << "\n";
  t << "  PSM: B(eps = 0.5) = " << r.b_half
    << ": partially covered cells act as fluid, grains shrink to their fully covered cells\n";
  t << "  verdict: " << (r.refused ? "REFUSED" : "accepted") << " with " << lbm::to_string(in.collision) << "\n";
  for (const auto& issue : st.issues)
    t << "  " << (issue.severity == lbm::Severity::warning ? "warning" : "error") << ": " << issue.problem
      << "; " << issue.advice_text(app::collision_key_words) << "\n";
  t << "  needed for stability (Re_cell <= " << re_max << "): dx <= " << r.dx_for_stability << " m ("
    << in.diameter / r.dx_for_stability << " cells per diameter), or viscosity >= " << r.viscosity_for_stability
    << " Pa s at this dx; accuracy (Re_cell ~ 10) needs dx <= " << 10 * nu / r.velocity << " m or mu >= "
    << r.velocity * r.dx / 10 * in.density << " Pa s\n";
  r.text = t.str();
  return r;
}

}  // namespace softsand::coupling

#include "apps/studies/packing.hpp"

namespace softsand::coupling {

PermeabilityResult packing_permeability(const PermeabilityInput& in) {
  const auto t0 = Clock::now();
  PermeabilityResult r;
  // Centres and diameters in cells, the period L in cells.
  std::vector<Vec3> c;
  std::vector<double> diameter;
  int L = 0;
  double d_kc = 0;  // the diameter of Kozeny-Carman, cells
  if (in.pack) {
    L = std::max(3, int(std::lround(in.pack->box * in.cells_per_diameter)));
    const double s = double(L) / in.pack->box;
    for (std::size_t i = 0; i < in.pack->centre.size(); ++i) {
      c.push_back(in.pack->centre[i] * s);
      diameter.push_back(in.pack->diameter[i] * s);
    }
    double d2 = 0, d3 = 0;
    for (double d : diameter) {
      d2 += d * d;
      d3 += d * d * d;
    }
    d_kc = d3 / d2;
    r.cells_per_diameter = s;
    r.porosity = in.pack->porosity;
  } else {
    double box = 0;
    const double d = in.cells_per_diameter;
    const std::vector<Vec3> fcc = jittered_fcc(in.fcc_cells, d, 1 - in.porosity, 4242, box);
    L = in.box_cells > 0 ? in.box_cells : int(std::lround(box));
    const double s = double(L) / box;
    for (const Vec3& x : fcc) c.push_back(x * s);
    diameter.assign(fcc.size(), d);
    d_kc = d;
    r.cells_per_diameter = d;
    r.porosity = 1 - double(c.size()) * pi / 6 * d * d * d / (double(L) * L * L);
  }
  r.spheres = int(c.size());
  r.period = L;
  r.cells = double(L) * L * L;

  const double dx = 1e-4, nu = 1e-6, rho = 1000;
  const lbm::LbmUnits units = lbm::LbmUnits::from_tau(dx, in.tau, nu, rho);
  const double n = r.porosity;
  r.k_kc = d_kc * d_kc * n * n * n / (180 * (1 - n) * (1 - n)) * dx * dx;
  // force for a superficial lattice speed ~ 1e-4 at the KC permeability
  const double g_lat = 1e-4 * units.nu_lattice() / (r.k_kc / (dx * dx));
  const double g_si = g_lat * rho * dx / (units.dt() * units.dt());

  dem::Domain dom;
  dom.hi = Vec3::Constant(L * dx);
  dom.periodic = {true, true, true};
  dem::DemSettings ds;
  ds.skin = 0.1 * dx;
  dem::DemSystem dem(dom, dem::MaterialTable{}, ds);
  for (std::size_t i = 0; i < c.size(); ++i)
    dem.add_particle(-1, 0, c[i] * dx, (0.5 * diameter[i] + in.radius_offset) * dx);
  const auto [opt, cp] = frozen_flow_settings(in, g_si);
  CoupledSystem sys(std::move(dem), {L, L, L}, units, cp, opt);
  sys.lattice().set_equilibrium(1.0, {0, 0, 0});
  auto superficial = [&] {
    const auto u = sys.velocity();
    const auto eps = sys.solid_fraction();
    double flux = 0;
    for (std::size_t q = 0; q < u.size(); ++q) flux += (1 - eps[q]) * u[q][0];
    return flux / double(u.size());
  };
  double prev = 0, U_prev = 0, dU_prev = 0;
  int settled = 0;
  const int chunk = 200;
  for (r.steps = 0; r.steps < in.max_steps;) {
    sys.run(chunk, chunk);
    r.steps += chunk;
    double F = 0;
    for (const Vec3& f : sys.hydro_force()) F += f.x();
    const bool drag_steady = prev != 0 && std::abs(F - prev) <= 1e-5 * std::abs(F);
    prev = F;
    bool flux_steady = true;
    if (in.remaining_tolerance > 0) {
      const double U = superficial(), dU = U - U_prev;
      const double ratio = dU_prev != 0 ? dU / dU_prev : 0;
      r.remaining = ratio > 0 && ratio < 1 ? std::abs(dU) * ratio / (1 - ratio) / std::abs(U) : INFINITY;
      settled = r.remaining <= in.remaining_tolerance ? settled + 1 : 0;
      flux_steady = settled >= 2;
      U_prev = U;
      dU_prev = dU;
    }
    if (drag_steady && flux_steady) {
      r.converged = true;
      break;
    }
  }
  double F = 0;
  for (const Vec3& f : sys.hydro_force()) F += f.x();
  const auto eps = sys.solid_fraction();
  const double U = superficial();
  const double V = std::pow(L * dx, 3);
  const double G = F / (n * V);
  double fluid_weight = 0;
  for (double e : eps) fluid_weight += 1 - psm_weight(std::min(1.0, e), in.tau, in.weighting);
  r.drag_sum = F;
  r.drag_over_pressure = F / (g_si * n * V);
  r.drag_over_applied = F / (g_si * fluid_weight * dx * dx * dx);
  r.k = rho * nu * U / G;
  r.ratio = r.k / r.k_kc;
  const double d_mean = in.pack ? r.cells_per_diameter * dx : in.cells_per_diameter * dx;
  r.k_over_d2 = r.k / (d_mean * d_mean);
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace softsand::coupling

#include "apps/studies/ten_cate_reference.hpp"

namespace softsand::coupling {

namespace {
// Linear interpolation of the recorded trajectory (times increasing) at t.
double at_time(const std::vector<double>& time, const std::vector<double>& y, double t) {
  const auto it = std::lower_bound(time.begin(), time.end(), t);
  if (it == time.begin()) return y.front();
  if (it == time.end()) return y.back();
  const std::size_t k = std::size_t(it - time.begin());
  const double w = (t - time[k - 1]) / (time[k] - time[k - 1]);
  return (1 - w) * y[k - 1] + w * y[k];
}

// The RMS differences against the measured curves, over the measured points inside the
// simulated span (the run ends at a gap of d/2; the measured curves go on to rest).
void compare_with_measured(int fluid, double d, SettlingResult& r) {
  if (r.time.size() < 2) return;
  r.compared_until = r.time.back();
  double su = 0, sh = 0;
  int nu = 0, nh = 0;
  for (const ten_cate::Point& q : ten_cate::measured_speed(fluid))
    if (q.t >= 0 && q.t <= r.compared_until) {
      const double e = (at_time(r.time, r.speed, q.t) - q.value) / r.u_reference;
      su += e * e;
      ++nu;
    }
  for (const ten_cate::Point& q : ten_cate::measured_gap(fluid))
    if (q.t >= 0 && q.t <= r.compared_until) {
      const double e = (at_time(r.time, r.height, q.t) - 0.5 * d) / d - q.value;
      sh += e * e;
      ++nh;
    }
  r.compared_points = nu;
  r.speed_rms = nu > 0 ? std::sqrt(su / nu) : NAN;
  r.gap_rms = nh > 0 ? std::sqrt(sh / nh) : NAN;
}
}  // namespace

SettlingResult settling_ten_cate(const SettlingInput& in) {
  const auto t0 = Clock::now();
  struct Fluid { double rho, mu, u; };
  constexpr Fluid fluids[4] = {{970, 0.373, 0.038}, {965, 0.212, 0.060}, {962, 0.113, 0.091}, {960, 0.058, 0.128}};
  if (in.fluid < 1 || in.fluid > 4) throw InputError("ten Cate fluid must be 1..4");
  const Fluid f = fluids[in.fluid - 1];
  SettlingResult r;
  r.u_infinity = f.u;
  for (const ten_cate::Point& q : ten_cate::measured_speed(in.fluid)) r.u_reference = std::max(r.u_reference, q.value);
  const double d = 0.015, rho_s = 1120;
  const double dx = d / in.cells_per_diameter;
  const int nx = int(std::lround(0.100 / dx)), nz = int(std::lround(0.160 / dx));
  const double u_lat = in.mach * std::sqrt(lbm::cs2);
  r.dt = u_lat * dx / f.u;
  const lbm::LbmUnits units = lbm::LbmUnits::from_dt(dx, r.dt, f.mu / f.rho, f.rho);
  r.tau = units.tau();

  dem::Domain dom;
  dom.hi = Vec3(nx * dx, nx * dx, nz * dx);
  dem::DemSettings ds;
  ds.gravity = true;
  ds.g = Vec3(0, 0, -9.81 * (1 - f.rho / rho_s));
  ds.skin = 0.1 * dx;
  dem::Material m;
  m.density = rho_s;
  dem::DemSystem dem(dom, dem::MaterialTable({m}), ds);
  dem.add_particle(-1, 0, Vec3(0.5 * nx * dx, 0.5 * nx * dx, 0.120 + 0.5 * d), 0.5 * d);  // gap 120 mm
  lbm::CollisionParams cp;
  cp.kind = in.collision;
  cp.tau = r.tau;
  CouplingOptions opt;
  opt.solid_collision = in.solid_collision;
  opt.precision = in.precision;
  CoupledSystem sys(std::move(dem), {nx, nx, nz}, units, cp, opt);
  for (lbm::Face face : {lbm::Face::x_min, lbm::Face::x_max, lbm::Face::y_min, lbm::Face::y_max, lbm::Face::z_min,
                         lbm::Face::z_max})
    sys.lattice().set_face(face, lbm::solid_flag);
  sys.lattice().set_equilibrium(1.0, {0, 0, 0});
  sys.lattice().finalize();
  const int max_steps = int(3.0 / r.dt);
  for (r.steps = 0; r.steps < max_steps; ++r.steps) {
    sys.step();
    const auto& p = sys.dem().particles();
    const double z = p.x[0].z(), w = -p.v[0].z();
    if (r.steps % 10 == 0 || z < 1.0 * d) {
      r.time.push_back(sys.dem().time());
      r.height.push_back(z);
      r.speed.push_back(w);
    }
    r.u_terminal = std::max(r.u_terminal, w);
    if (z < 1.0 * d) break;
    if (r.steps % 100 == 0) sys.check_fluid();
  }
  r.error = r.u_terminal / r.u_reference - 1;
  r.error_infinity = r.u_terminal / r.u_infinity - 1;
  compare_with_measured(in.fluid, d, r);
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace softsand::coupling
