// Not a test: runs the coupling's verify-level studies by hand until `softsand verify`
// wires them. Usage: verify_coupled_run drag [d...] | drag1 d c [bgk|trt|regularized] [tau]
//   | variants [tau [d...]] (the PSM variant study, markdown) | fit d c [tau] (radius offset)
// permeability d [fcc_cells [L]]: L = 3 d gives the same pack at every resolution.
// Environment: SOLID=sc1|sc2|sc3 (drag1, fit, permeability, settling, the radius variant),
// RADIUS_OFFSET=<cells> (variants, permeability), VARIANTS=<names joined by |> (variants),
// LAMBDA, TOLERANCE, MAXSTEPS (drag1; for instruction counts at a fixed step count),
// PRECISION=single (drag1: populations stored in single precision).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "apps/studies/bench_coupled.hpp"
#include "apps/studies/verify_coupled.hpp"

using namespace softsand;
using namespace softsand::coupling;

namespace {
lbm::CollisionKind kind_of(const std::string& s) {
  if (const auto k = lbm::collision_kind(s)) return *k;
  std::fprintf(stderr, "unknown collision operator '%s'\n", s.c_str());
  std::exit(2);
}
// SOLID=sc1|sc2|sc3 (default sc1)
SolidCollision solid_of_env() {
  const char* s = std::getenv("SOLID");
  const std::string v = s ? s : "sc1";
  if (v == "sc2") return SolidCollision::superposition;
  if (v == "sc3") return SolidCollision::solid_equilibrium_bounce_back;
  return SolidCollision::nonequilibrium_bounce_back;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "drag";
  if (what == "drag1" && argc >= 4) {
    DragCase c;
    c.cells_per_diameter = std::atof(argv[2]);
    c.solid_fraction = std::atof(argv[3]);
    if (argc > 4) c.collision = kind_of(argv[4]);
    if (argc > 5) c.tau = std::atof(argv[5]);
    c.solid_collision = solid_of_env();
    if (const char* l = std::getenv("LAMBDA")) c.trt_lambda = std::atof(l);
    if (const char* tol = std::getenv("TOLERANCE")) c.tolerance = std::atof(tol);
    c.max_steps = std::getenv("MAXSTEPS") ? std::atoi(std::getenv("MAXSTEPS")) : 400000;
    if (const char* p = std::getenv("PRECISION"); p && std::string(p) == "single")
      c.precision = lbm::Precision::single_precision;
    const DragResult r = drag_simple_cubic(c);
    std::printf("L %d a %.3f K %.4f K_ref %.4f error %.2f%% Re %.2e steps %d %.2f s %s\n", r.period, r.radius, r.K,
                r.K_ref, 100 * r.error, r.reynolds, r.steps, r.seconds, r.converged ? "" : "NOT CONVERGED");
    return 0;
  }
  if (what == "fit" && argc >= 4) {
    DragCase c;
    c.solid_collision = solid_of_env();
    c.cells_per_diameter = std::atof(argv[2]);
    c.solid_fraction = std::atof(argv[3]);
    if (argc > 4) c.tau = std::atof(argv[4]);
    std::printf("radius offset %.4f cells\n", fit_radius_offset(c));
    return 0;
  }
  if (what == "variants") {
    const double tau = argc > 2 ? std::atof(argv[2]) : 1.0;
    std::vector<double> d;
    for (int i = 3; i < argc; ++i) d.push_back(std::atof(argv[i]));
    if (d.empty()) d = {6, 8, 12, 16};
    const std::string only = std::getenv("VARIANTS") ? std::getenv("VARIANTS") : "";
    DragCase nt;
    nt.tau = tau;
    std::vector<PsmVariant> vs;
    auto add = [&](const std::string& name, DragCase c) {
      if (only.empty() || only.find(name) != std::string::npos) vs.push_back({name, c});
    };
    DragCase c = nt;
    add("NT + SC1 (default)", c);
    c.weighting = Weighting::solid_fraction;
    add("B = eps + SC1", c);
    for (Weighting w : {Weighting::noble_torczynski, Weighting::solid_fraction})
      for (SolidCollision sc : {SolidCollision::superposition, SolidCollision::solid_equilibrium_bounce_back}) {
        c = nt;
        c.weighting = w;
        c.solid_collision = sc;
        add(std::string(w == Weighting::noble_torczynski ? "NT + " : "B = eps + ") +
                (sc == SolidCollision::superposition ? "SC2" : "SC3"), c);
      }
    for (SolidCollision sc : {SolidCollision::nonequilibrium_bounce_back, SolidCollision::solid_equilibrium_bounce_back})
      for (double lambda : {1.0 / 4, 1.0 / 12}) {
        c = nt;
        c.trt_lambda = lambda;
        c.solid_collision = sc;
        add(std::string(sc == SolidCollision::nonequilibrium_bounce_back ? "NT + SC1" : "NT + SC3") + ", Lambda " +
                std::to_string(lambda).substr(0, 6),
            c);
      }
    if (const char* off = std::getenv("RADIUS_OFFSET")) {
      c = nt;
      c.solid_collision = solid_of_env();
      c.radius_offset = std::atof(off);
      add(std::string("NT + ") + to_string(c.solid_collision) + ", radius + " + off + " dx", c);
    }
    std::fputs(psm_variant_study(vs, d, {0.064, 0.125, 0.216, 0.343}).markdown.c_str(), stdout);
    return 0;
  }
  if (what == "drag") {
    std::vector<double> d;
    for (int i = 2; i < argc; ++i) d.push_back(std::atof(argv[i]));
    if (d.empty()) d = {6, 8, 12, 16};
    std::fputs(drag_study(d).text.c_str(), stdout);
    return 0;
  }
  if (what == "permeability") {
    PermeabilityInput in;
    if (argc > 2) in.cells_per_diameter = std::atof(argv[2]);
    if (argc > 3) in.fcc_cells = std::atoi(argv[3]);
    in.solid_collision = solid_of_env();
    if (const char* off = std::getenv("RADIUS_OFFSET")) in.radius_offset = std::atof(off);
    if (argc > 4) in.box_cells = std::atoi(argv[4]);
    const PermeabilityResult r = packing_permeability(in);
    std::printf("permeability: %d spheres, L %d, porosity %.3f, k %.4e m^2, k_KC %.4e m^2, k/k_KC %.3f, %d steps, "
                "%.1f s%s\n", r.spheres, r.period, r.porosity, r.k, r.k_kc, r.ratio, r.steps, r.seconds,
                r.converged ? "" : " NOT CONVERGED");
    std::printf("seepage force: sum of drag %.4e N = %.6f x the pressure drop's g n V, %.6f x the applied "
                "g sum(1 - B) dx^3\n", r.drag_sum, r.drag_over_pressure, r.drag_over_applied);
    return 0;
  }
  if (what == "settling") {
    SettlingInput in;
    if (argc > 2) in.fluid = std::atoi(argv[2]);
    if (argc > 3) in.cells_per_diameter = std::atof(argv[3]);
    in.solid_collision = solid_of_env();
    const SettlingResult r = settling_ten_cate(in);
    for (std::size_t i = 0; i < r.time.size(); i += 10)
      std::printf("t %.3f s  z %.4f m  w %.4f m/s\n", r.time[i], r.height[i], r.speed[i]);
    std::printf("ten Cate E%d at %g cells/d: u_max %.4f m/s; measured in the box %.4f (error %+.2f%%), u_inf %.4f "
                "(%+.2f%%); RMS against the measured curve up to %.2f s (%d points): speed %.2f%% of u_box, gap "
                "%.3f d; tau %.4f, dt %.3e s, %d steps, %.1f s\n",
                in.fluid, in.cells_per_diameter, r.u_terminal, r.u_reference, 100 * r.error, r.u_infinity,
                100 * r.error_infinity, r.compared_until, r.compared_points, 100 * r.speed_rms, r.gap_rms, r.tau, r.dt,
                r.steps, r.seconds);
    return 0;
  }
  if (what == "stiff") {
    StiffCaseInput in;
    if (argc > 2) in.pressure = std::atof(argv[2]);
    std::fputs(stiff_case(in).text.c_str(), stdout);
    in.collision = lbm::CollisionKind::trt;
    std::fputs(stiff_case(in).text.c_str(), stdout);
    return 0;
  }
  if (what == "bench" || what == "bench_mobile") {
    BenchCoupledOptions o;
    o.mobile = what == "bench_mobile";
    if (argc > 2) o.steps = std::atoi(argv[2]);
    if (argc > 3) o.remap_distance = std::atof(argv[3]);
    std::fputs(bench_coupled(o).text.c_str(), stdout);
    return 0;
  }
  std::fprintf(stderr, "unknown study %s\n", what.c_str());
  return 2;
}
