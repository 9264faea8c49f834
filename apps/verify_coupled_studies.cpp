// `softsand verify`: the coupled LBM-DEM studies (drag on a simple cubic array, Kozeny-Carman
// permeability, ten Cate settling, the stiff 0.1 cP case), as verify benchmarks. The scenes
// themselves are apps/studies/verify_coupled.hpp; this file only chooses the resolutions and
// turns the results into rows. See verify.hpp.
#include "apps/verify.hpp"

#include "apps/studies/packing.hpp"
#include "apps/studies/verify_coupled.hpp"
#include "apps/text_format.hpp"
#include "lbm/collision_table.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace softsand::app::verify {

std::vector<Benchmark> coupled_drag(bool quick, lbm::Precision precision) {
  const std::vector<double> cs = quick ? std::vector<double>{0.125, 0.216, 0.343}
                                       : std::vector<double>{0.064, 0.125, 0.216, 0.343};
  const std::vector<double> ds = quick ? std::vector<double>{6, 8} : std::vector<double>{6, 8, 12, 16};
  std::vector<Benchmark> out;
  for (double c : cs) {
    Benchmark b;
    b.name = "coupled_drag_c" + fmt("%.3f", c);
    b.parameter = "resolution";
    {
      std::ostringstream r;
      r << "Zick & Homsy (1982) dimensionless drag K = F / (6 pi mu a U) of a simple cubic array at solid fraction c = "
        << c << " (K_ZH = " << coupling::zick_homsy_drag(c)
        << "), one fixed sphere in a periodic cube, Stokes flow driven by a body force (Re ~ 1e-3), PSM "
           "Noble-Torczynski, TRT tau = 1; resolution = cells per sphere diameter; error = |K/K_ZH - 1| at a steady "
           "force (relative change < 1e-5 over 200 steps)";
      b.reference = r.str();
    }
    // PSM underestimates the drag (fluid penetrates the partially covered cells; the error
    // depends on tau). It falls at about second order with the resolution, but the local
    // order between 6 and 8 cells is lower, so the pass criterion is the finest run's error.
    b.note = "PSM drag is below Zick & Homsy at every resolution (penetration of partially covered cells, "
             "tau-dependent); about second order, not a pass criterion";
    b.max_error = quick ? 0.35 : 0.12;
    b.show = {"signed_error", "K", "K_ref"};
    for (double d : ds) {
      coupling::DragCase dc;
      dc.cells_per_diameter = d;
      dc.solid_fraction = c;
      dc.precision = precision;
      const coupling::DragResult r = coupling::drag_simple_cubic(dc);
      RunResult rr;
      rr.h = d;
      rr.error = r.converged ? std::abs(r.error) : NAN;
      rr.wall_s = r.seconds;
      rr.steps = double(r.steps);
      rr.extra = {{"signed_error", r.error},      {"K", r.K},          {"K_ref", r.K_ref},
                  {"period_cells", double(r.period)}, {"reynolds", r.reynolds}, {"converged", r.converged ? 1.0 : 0.0}};
      b.runs.push_back(rr);
    }
    b.observed_order = observed_order(b.runs, true);
    out.push_back(std::move(b));
  }
  return out;
}

Benchmark coupled_permeability(bool quick) {
  Benchmark b;
  b.name = "coupled_permeability";
  b.parameter = "resolution";
  b.reference = "Kozeny-Carman k_KC = d^2 n^3 / (180 (1 - n)^2) for a fixed pack of 32 spheres (jittered FCC, 2^3 "
                "unit cells, porosity n ~ 0.4) in a periodic cube, body-force Stokes flow, PSM Noble-Torczynski, TRT "
                "tau = 1; k = mu U / G; resolution = cells per sphere diameter; error = |k/k_KC - 1|; seepage force: the "
                "grains' summed drag over the pressure drop's force g n V (drag_over_pressure) and over the body force "
                "the PSM applies, g sum (1 - B) dx^3 (drag_over_applied, 1 in steady state)";
  b.note = "Kozeny-Carman is an empirical fit for random beds (Carman constant 180) and the pack is ordered, so the "
           "ratio converges to a value near but not at 1: no order is expected";
  b.max_error = quick ? 1.5 : 0.3;
  b.show = {"ratio", "porosity", "drag_over_pressure", "drag_over_applied"};
  const std::vector<double> ds = quick ? std::vector<double>{8} : std::vector<double>{8, 12, 16};
  for (double d : ds) {
    coupling::PermeabilityInput in;
    in.cells_per_diameter = d;
    const coupling::PermeabilityResult r = coupling::packing_permeability(in);
    RunResult rr;
    rr.h = d;
    rr.error = r.converged ? std::abs(r.ratio - 1) : NAN;
    rr.wall_s = r.seconds;
    rr.steps = double(r.steps);
    rr.extra = {{"ratio", r.ratio},
                {"porosity", r.porosity},
                {"drag_over_pressure", r.drag_over_pressure},
                {"drag_over_applied", r.drag_over_applied},
                {"spheres", double(r.spheres)},
                {"period_cells", double(r.period)},
                {"converged", r.converged ? 1.0 : 0.0}};
    b.runs.push_back(rr);
  }
  return b;
}

namespace {
// The PSM variants of the pack study: benchmark name, description, case fields.
struct PackVariant {
  const char* name;
  const char* label;
  coupling::Weighting weighting;
  coupling::SolidCollision solid;
  double trt_lambda;
  double reference_cells;  // the finest resolution, the reference of the others
};
constexpr PackVariant pack_variants[] = {
    {"coupled_pack_sc1", "Noble-Torczynski + SC1 (default)", coupling::Weighting::noble_torczynski,
     coupling::SolidCollision::nonequilibrium_bounce_back, 3.0 / 16, 24},
    {"coupled_pack_sc3", "Noble-Torczynski + SC3", coupling::Weighting::noble_torczynski,
     coupling::SolidCollision::solid_equilibrium_bounce_back, 3.0 / 16, 24},
    {"coupled_pack_sc3_lambda12", "Noble-Torczynski + SC3, TRT Lambda = 1/12", coupling::Weighting::noble_torczynski,
     coupling::SolidCollision::solid_equilibrium_bounce_back, 1.0 / 12, 24},
    // B = eps keeps a slow drift at 12 cells (not steady after 6000 steps, k still falling by
    // ~1e-4 per 100 steps): a 24-cell reference would take over 20 min here, so its reference
    // is its 12-cell run, stopped at max_steps (reported as not converged).
    {"coupled_pack_beps", "B = eps + SC1", coupling::Weighting::solid_fraction,
     coupling::SolidCollision::nonequilibrium_bounce_back, 3.0 / 16, 12},
};
}  // namespace

std::vector<std::string> coupled_pack_names() {
  std::vector<std::string> out;
  for (const PackVariant& v : pack_variants) out.push_back(v.name);
  return out;
}

std::vector<Benchmark> coupled_pack(bool quick, const std::function<bool(const std::string&)>& selected) {
  std::vector<Benchmark> out;
  // quick: the default variant only (a 12- and a 6-cell run take ~25 s on 2 loaded cores)
  auto runs = [&](const PackVariant& v) { return selected(v.name) && (!quick || &v == &pack_variants[0]); };
  bool any = false;
  for (const PackVariant& v : pack_variants) any = any || runs(v);
  if (!any) return out;
  // The paper's sand (truncated normal, [0.9, 1.8] mm, mean 1.363 mm, sd 0.3 mm) at porosity
  // 0.4. 72 grains: a period of 4.07 mean diameters holds the three largest diameters (plus
  // the skin) the DEM's periodic grid needs; the 24-cell reference is 98^3 cells.
  coupling::RandomPackSpec ps;
  ps.grains = 72;
  const auto t_pack = std::chrono::steady_clock::now();
  const coupling::RandomPack pack = coupling::random_dense_pack(ps);
  const double pack_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_pack).count();
  for (const PackVariant& v : pack_variants) {
    if (!runs(v)) continue;
    // Finest first: it is the reference of the others, and the last (coarsest) run carries
    // the pass criterion.
    std::vector<double> ds = quick ? std::vector<double>{12, 6} : std::vector<double>{24, 12, 8, 6};
    while (ds.front() > v.reference_cells) ds.erase(ds.begin());
    Benchmark b;
    b.name = v.name;
    b.parameter = "resolution";
    {
      std::ostringstream r;
      r.precision(4);
      r << "Permeability of a random pack of " << pack.centre.size()
        << " grains of the paper's sand (truncated normal d in [0.9, 1.8] mm, mean 1.363 mm, sd 0.3 mm; sample mean "
        << pack.mean_diameter_m * 1e3 << " mm) at porosity " << pack.porosity
        << ", densified by the DEM (random sequential addition at solid fraction 0.3, frictionless radius growth "
           "in a periodic box, "
        << pack.dem_steps << " DEM steps, largest overlap " << pack.max_overlap << " of a diameter, " << pack_s
        << " s), fixed, in a periodic cube of " << pack.box
        << " mean diameters, body-force Stokes flow, PSM " << v.label
        << ", TRT tau = 1; resolution = cells per mean diameter (the period rounded to whole cells, the whole pack "
           "scaled to it); error = |k/k_ref - 1| (k in units of the mean diameter squared, k_over_d2) against the "
           "same variant on the same pack at "
        << ds.front()
        << " cells (the first row; a reference that does not converge is the state after 6000 steps, its own "
           "error null); steady state: drag change < 1e-5 over 200 steps and the remaining change of the "
           "flux, extrapolated from its geometric decay, < 1e-4; a run whose grains' summed drag does not balance the "
           "applied body force g sum (1 - B) dx^3 to 1e-4 counts as failed; ratio_kc = k/k_KC (Kozeny-Carman with "
           "the Sauter mean diameter), drag_over_pressure = drag / (g n V)";
      b.reference = r.str();
    }
    b.note = "error against the same variant at the finest resolution; pass: the coarsest run's error within the bound";
    // Regression bounds above the measured 6-cell errors (docs/verify/psm_variants.md).
    b.max_error = quick ? 1.0 : 2.0;
    b.show = {"signed_error", "k_over_d2", "ratio_kc", "drag_over_applied", "drag_over_pressure",
              "ns_per_cell_step", "converged"};
    double k_ref = NAN;
    for (double d : ds) {
      coupling::PermeabilityInput in;
      in.pack = &pack;
      in.cells_per_diameter = d;
      in.weighting = v.weighting;
      in.solid_collision = v.solid;
      in.trt_lambda = v.trt_lambda;
      in.remaining_tolerance = 1e-4;
      in.max_steps = 6000;  // the steady runs stop after 800-2000 steps
      const coupling::PermeabilityResult r = coupling::packing_permeability(in);
      // k / d^2: the lattice spacing is fixed, so the pack's size in metres follows the resolution
      if (std::isnan(k_ref)) k_ref = r.k_over_d2;
      const bool balanced = std::abs(r.drag_over_applied - 1) <= 1e-4;
      RunResult rr;
      rr.h = d;
      rr.error = r.converged && balanced ? std::abs(r.k_over_d2 / k_ref - 1) : NAN;
      rr.wall_s = r.seconds;
      rr.steps = double(r.steps);
      rr.extra = {{"signed_error", r.k_over_d2 / k_ref - 1},
                  {"k_over_d2", r.k_over_d2},
                  {"ratio_kc", r.ratio},
                  {"porosity", r.porosity},
                  {"drag_over_applied", r.drag_over_applied},
                  {"drag_over_pressure", r.drag_over_pressure},
                  {"cells_per_mean_diameter", r.cells_per_diameter},
                  {"period_cells", double(r.period)},
                  {"remaining", r.remaining},
                  {"ns_per_cell_step", 1e9 * r.seconds / (r.cells * std::max(1, r.steps))},
                  {"spheres", double(r.spheres)},
                  {"converged", r.converged ? 1.0 : 0.0}};
      b.runs.push_back(rr);
    }
    b.observed_order = observed_order(b.runs, true);
    out.push_back(std::move(b));
  }
  return out;
}

std::vector<SettlingStudy> coupled_settling(bool quick, lbm::Precision precision) {
  struct Plan { int fluid; std::vector<double> ds; };
  const std::vector<Plan> plans =
      quick ? std::vector<Plan>{{2, {6}}} : std::vector<Plan>{{1, {8}}, {2, {6, 8, 12}}, {3, {8}}, {4, {8}}};
  constexpr const char* fluids[4] = {"E1: rho 970 kg/m^3, mu 0.373 Pa s, u 0.038 m/s, Re 1.5",
                                     "E2: rho 965 kg/m^3, mu 0.212 Pa s, u 0.060 m/s, Re 4.1",
                                     "E3: rho 962 kg/m^3, mu 0.113 Pa s, u 0.091 m/s, Re 11.6",
                                     "E4: rho 960 kg/m^3, mu 0.058 Pa s, u 0.128 m/s, Re 32"};
  std::vector<SettlingStudy> out;
  for (const Plan& p : plans) {
    SettlingStudy s;
    Benchmark& b = s.bench;
    b.name = "coupled_settling_E" + std::to_string(p.fluid);
    b.parameter = "resolution";
    b.reference = std::string("ten Cate et al. (2002), a sphere (d = 15 mm, 1120 kg/m^3) settling in a closed 100 x "
                              "100 x 160 mm box of silicone oil ") +
                  fluids[p.fluid - 1] +
                  " (u = u_inf, unbounded); released with a gap of 120 mm, run until the gap is d/2; PSM "
                  "Noble-Torczynski, TRT, Mach 0.08 of u_inf; resolution = cells per sphere diameter; reference "
                  "u_box = the largest speed of the measured trajectory in the box (the paper's Fig. 5, digitised "
                  "copy of the MUSUBI project, apps/studies/ten_cate_reference.hpp); error = |u_max/u_box - 1|; "
                  "speed_rms = RMS of (u(t) - u_exp(t))/u_box over the measured points up to the run's end, gap_rms "
                  "the same for the gap h/d";
    b.note = "the signed error changes sign with resolution (the experiment is the reference, not a converged "
             "solution): no order is expected";
    b.max_error = 0.1;
    b.show = {"signed_error", "u_terminal", "u_reference", "error_u_inf", "speed_rms", "gap_rms", "tau"};
    for (double d : p.ds) {
      coupling::SettlingInput in;
      in.fluid = p.fluid;
      in.cells_per_diameter = d;
      in.precision = precision;
      const coupling::SettlingResult r = coupling::settling_ten_cate(in);
      RunResult rr;
      rr.h = d;
      rr.error = std::abs(r.error);
      rr.wall_s = r.seconds;
      rr.steps = double(r.steps);
      rr.extra = {{"signed_error", r.error},
                  {"u_terminal", r.u_terminal},
                  {"u_reference", r.u_reference},
                  {"u_infinity", r.u_infinity},
                  {"error_u_inf", r.error_infinity},
                  {"speed_rms", r.speed_rms},
                  {"gap_rms", r.gap_rms},
                  {"tau", r.tau},
                  {"dt", r.dt}};
      b.runs.push_back(rr);
      s.trajectories.push_back({d, r.time, r.height, r.speed});
      s.fluid = p.fluid;
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<StiffVerdict> coupled_stiff() {
  std::vector<StiffVerdict> out;
  for (lbm::CollisionKind k : {lbm::CollisionKind::regularized, lbm::CollisionKind::trt}) {
    const auto t0 = std::chrono::steady_clock::now();
    coupling::StiffCaseInput in;
    in.collision = k;
    in.pressure = 3000;
    const coupling::StiffCaseReport r = coupling::stiff_case(in);
    StiffVerdict v;
    v.collision = lbm::to_string(k);
    v.pressure = in.pressure;
    v.viscosity = in.viscosity;
    v.cells_per_diameter = in.cells_per_diameter;
    v.tau = r.tau;
    v.mach = r.mach;
    v.cell_reynolds = r.cell_reynolds;
    v.refused = r.refused;
    v.dx_for_stability = r.dx_for_stability;
    v.cells_per_diameter_for_stability = r.dx_for_stability > 0 ? in.diameter / r.dx_for_stability : NAN;
    v.viscosity_for_stability = r.viscosity_for_stability;
    v.text = r.text;
    // The reasons are the report's "error:" lines.
    std::istringstream lines(r.text);
    for (std::string line; std::getline(lines, line);) {
      const auto at = line.find("error: ");
      if (at != std::string::npos) v.reason += (v.reason.empty() ? "" : " | ") + line.substr(at + 7);
    }
    if (!v.refused) v.reason = "accepted";
    v.ok = v.refused && !v.reason.empty() && std::isfinite(v.dx_for_stability) && v.dx_for_stability > 0 &&
           std::isfinite(v.viscosity_for_stability) && v.viscosity_for_stability > 0;
    v.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace softsand::app::verify
