// Not a test: runs the coupling's verify-level studies by hand until `softsand verify`
// wires them. Usage: verify_coupled_run drag [d...] | drag1 d c [bgk|trt|regularized] [tau]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "coupling/bench_coupled.hpp"
#include "coupling/verify_coupled.hpp"

using namespace softsand;
using namespace softsand::coupling;

namespace {
lbm::CollisionKind kind_of(const std::string& s) {
  if (const auto k = lbm::collision_kind(s)) return *k;
  std::fprintf(stderr, "unknown collision operator '%s'\n", s.c_str());
  std::exit(2);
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
    const DragResult r = drag_simple_cubic(c);
    std::printf("L %d a %.3f K %.4f K_ref %.4f error %.2f%% Re %.2e steps %d %.2f s %s\n", r.period, r.radius, r.K,
                r.K_ref, 100 * r.error, r.reynolds, r.steps, r.seconds, r.converged ? "" : "NOT CONVERGED");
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
    const PermeabilityResult r = packing_permeability(in);
    std::printf("permeability: %d spheres, L %d, porosity %.3f, k %.4e m^2, k_KC %.4e m^2, k/k_KC %.3f, %d steps, "
                "%.1f s%s\n", r.spheres, r.period, r.porosity, r.k, r.k_kc, r.ratio, r.steps, r.seconds,
                r.converged ? "" : " NOT CONVERGED");
    return 0;
  }
  if (what == "settling") {
    SettlingInput in;
    if (argc > 2) in.fluid = std::atoi(argv[2]);
    if (argc > 3) in.cells_per_diameter = std::atof(argv[3]);
    const SettlingResult r = settling_ten_cate(in);
    for (std::size_t i = 0; i < r.time.size(); i += 10)
      std::printf("t %.3f s  z %.4f m  w %.4f m/s\n", r.time[i], r.height[i], r.speed[i]);
    std::printf("ten Cate E%d: u_terminal %.4f m/s, measured %.4f, error %.2f%%, tau %.4f, dt %.3e s, %d steps, %.1f s\n",
                in.fluid, r.u_terminal, r.u_reference, 100 * r.error, r.tau, r.dt, r.steps, r.seconds);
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
