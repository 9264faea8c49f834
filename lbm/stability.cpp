#include "lbm/stability.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace softsand::lbm {

double max_cell_reynolds(CollisionKind kind, double tau) {
  (void)tau;  // measured at tau = 0.5 + 1e-4 and applied at any tau (collision_table.hpp)
  return collision_info(kind).max_cell_reynolds;
}

std::string operator_words(const std::vector<CollisionKind>& kinds) {
  std::string s = "the ";
  for (std::size_t i = 0; i < kinds.size(); ++i) s += std::string(i ? " or " : "") + to_string(kinds[i]);
  return s + " operator";
}

std::string StabilityIssue::advice_text(OperatorWords words) const {
  std::string s = advice;
  if (!operators.empty()) s += (s.empty() ? "use " : ", or use ") + words(operators);
  return s + advice_tail;
}

bool StabilityReport::has(Severity s) const {
  for (const auto& i : issues)
    if (i.severity == s) return true;
  return false;
}

std::string StabilityReport::text(OperatorWords words) const {
  std::ostringstream s;
  s << "LBM stability (" << to_string(collision) << "): dx = " << dx << " m, dt = " << dt
    << " s, tau = " << tau << ", lattice viscosity = " << nu_lattice << "\n"
    << "  expected speed " << velocity << " m/s = " << velocity_lattice
    << " lattice (Mach " << mach << "), delta rho/rho = " << delta_rho_over_rho
    << ", cell Reynolds number = " << cell_reynolds << "\n";
  if (issues.empty()) s << "  ok\n";
  for (const auto& i : issues) {
    s << "  " << (i.severity == Severity::warning ? "warning" : i.severity == Severity::error ? "error" : "fatal")
      << ": " << i.problem << "\n    advice: " << i.advice_text(words) << "\n";
  }
  return s.str();
}

StabilityReport assess_stability(const LbmUnits& u, const StabilityInput& in) {
  StabilityReport r;
  r.collision = in.collision;
  r.dx = u.dx();
  r.dt = u.dt();
  r.tau = u.tau();
  r.nu_lattice = u.nu_lattice();
  const double c2 = u.lattice_speed() * u.lattice_speed();
  r.delta_rho_over_rho = std::abs(in.max_pressure_difference) / (u.rho() * c2 * cs2);
  const double bernoulli = std::sqrt(2.0 * std::abs(in.max_pressure_difference) / u.rho());
  r.velocity = in.max_velocity > 0 ? in.max_velocity : bernoulli;
  r.velocity_lattice = u.velocity_to_lattice(r.velocity);
  r.mach = r.velocity_lattice / std::sqrt(cs2);
  r.cell_reynolds = r.velocity * u.dx() / u.nu();

  auto add = [&](Severity sev, std::string p, std::string a, std::vector<CollisionKind> ops = {},
                 std::string tail = "") {
    r.issues.push_back({sev, std::move(p), std::move(a), std::move(ops), std::move(tail)});
  };
  std::ostringstream p;
  if (!(r.tau > 0.5)) {
    p << "tau = " << r.tau << " <= 0.5 (zero or negative viscosity)";
    add(Severity::fatal, p.str(), "increase dt or the viscosity, or use a larger dx");
    return r;
  }
  // dt that would bring Mach to 0.1 at this dx (velocity_lattice scales with dt).
  const double dt_mach = r.mach > 0 ? u.dt() * 0.1 / r.mach : u.dt();
  if (r.mach > 0.5) {
    p.str("");
    p << "expected Mach number " << r.mach << " > 0.5: the lattice cannot carry this speed";
    std::ostringstream a;
    a << "reduce dt to about " << dt_mach << " s (Mach 0.1) or lower the driving pressure";
    add(Severity::error, p.str(), a.str());
  } else if (r.mach > 0.2) {
    p.str("");
    p << "expected Mach number " << r.mach << " > 0.2: compressibility errors of order Ma^2";
    std::ostringstream a;
    a << "reduce dt to about " << dt_mach << " s for Mach 0.1";
    add(Severity::warning, p.str(), a.str());
  }
  if (r.delta_rho_over_rho > 0.2) {
    p.str("");
    p << "density variation delta rho/rho = " << r.delta_rho_over_rho
      << " > 0.2 from the pressure difference: not a weakly compressible flow";
    add(Severity::error, p.str(), "reduce dt (delta rho/rho scales with dt^2)");
  } else if (r.delta_rho_over_rho > 0.05) {
    p.str("");
    p << "density variation delta rho/rho = " << r.delta_rho_over_rho
      << " > 0.05: compressibility error of that order in the flow rate";
    add(Severity::warning, p.str(), "reduce dt (delta rho/rho scales with dt^2)");
  }
  const double re_max = max_cell_reynolds(in.collision, r.tau);
  if (r.cell_reynolds > re_max) {
    p.str("");
    p << "cell Reynolds number " << r.cell_reynolds << " exceeds " << re_max << ", the largest at"
      << " which " << to_string(in.collision) << " stayed bounded in the stiff test";
    std::ostringstream a;
    a << "refine dx to about " << re_max * u.nu() / r.velocity << " m (Re_cell = u dx / nu does"
      << " not depend on dt)";
    std::vector<CollisionKind> ops;
    if (!collision_info(in.collision).damps_ghost_modes) ops.push_back(ghost_damping_collision().kind);
    add(Severity::error, p.str(), a.str(), ops,
        in.max_velocity <= 0 ? ", or give the expected speed if it is below the Bernoulli bound" : "");
  }
  if (const double weak = collision_info(in.collision).weak_ghost_damping_below; r.tau < weak) {
    p.str("");
    p << "tau = " << r.tau << " < " << weak << " with " << to_string(in.collision) << ": weakly damped ghost modes";
    std::vector<CollisionKind> others;
    for (const CollisionInfo& c : collision_table)
      if (c.weak_ghost_damping_below <= r.tau) others.push_back(c.kind);
    add(Severity::warning, p.str(), "", others);
  }
  if (in.pressure_boundaries && r.tau < 0.55) {
    // tests/lbm "Hele-Shaw cell at tau = 0.51": only the regularized bulk with
    // zero-gradient boundary velocity stayed bounded.
    if (in.extrapolated_velocity) {
      p.str("");
      p << "tau = " << r.tau << " < 0.55 with velocity-extrapolating pressure boundaries:"
        << " they blew up at staircase cells in the low-tau Hele-Shaw test";
      add(Severity::error, p.str(), "set extrapolate_velocity: false on the pressure boundaries");
    }
    if (!collision_info(in.collision).damps_ghost_modes) {
      p.str("");
      p << "tau = " << r.tau << " < 0.55 with pressure boundaries and " << to_string(in.collision)
        << ": unstable in the low-tau Hele-Shaw test";
      add(Severity::error, p.str(), "", {ghost_damping_collision().kind});
    }
  }
  if (r.tau > 2.0) {
    p.str("");
    p << "tau = " << r.tau << " > 2: bounce-back walls slip by a tau-dependent amount"
      << (collision_info(in.collision).walls_in_place ? " (" + std::string(to_string(in.collision)) + " keeps them in place)" : "");
    std::vector<CollisionKind> keeps;
    for (const CollisionInfo& c : collision_table)
      if (c.walls_in_place) keeps.push_back(c.kind);
    add(Severity::warning, p.str(), "reduce dt", keeps, " (Lambda = 3/16)");
  }
  return r;
}

void enforce(const StabilityReport& report, StabilityPolicy policy, OperatorWords words) {
  if (report.has(Severity::fatal) ||
      (policy == StabilityPolicy::refuse && report.has(Severity::error)))
    throw InputError("the LBM setup is refused:\n" + report.text(words));
}

}  // namespace softsand::lbm
