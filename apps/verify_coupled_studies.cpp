// `softsand verify`: the coupled LBM-DEM studies (drag on a simple cubic array, Kozeny-Carman
// permeability, ten Cate settling, the stiff 0.1 cP case), as verify benchmarks. The scenes
// themselves are apps/studies/verify_coupled.hpp; this file only chooses the resolutions and
// turns the results into rows. See verify.hpp.
#include "apps/verify.hpp"

#include "apps/studies/verify_coupled.hpp"
#include "apps/text_format.hpp"
#include "lbm/collision_table.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace softsand::app::verify {

std::vector<Benchmark> coupled_drag(bool quick) {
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

std::vector<SettlingStudy> coupled_settling(bool quick) {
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
                  "copy of the MUSUBI project, coupling/ten_cate_reference.hpp); error = |u_max/u_box - 1|; "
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
