#include "lbm/flux.hpp"

#include "core/parallel.hpp"

namespace softsand::lbm {

namespace {

void add_links(const Lattice& lat, const LinkList& links, std::vector<double>& per_bc) {
  // Fixed-order serial sum: a few 1e5 links at most, and the result must not depend on the
  // thread count.
  for (std::size_t l = 0; l < links.size(); ++l) {
    const Index x = links.cell[l];
    const int i = links.dir[l];
    const double in = lat.f_step_input(i)[x - lat.offset(i)];
    const double out = lat.f_step_input(opposite(i))[x];
    per_bc[links.bc[l]] += in - out;
  }
}

}  // namespace

std::vector<double> boundary_inflow(const Lattice& lat) {
  std::vector<double> per_bc(std::size_t(lat.boundary_count()) + 1, 0.0);
  add_links(lat, lat.wall_links(), per_bc);
  add_links(lat, lat.pressure_links(), per_bc);
  return per_bc;
}

double fluid_mass(const Lattice& lat) {
  const auto& runs = lat.runs();
  return deterministic_sum<double>(runs.size(), [&](std::size_t r) {
    double m = 0;
    for (Index n = runs[r].begin; n < runs[r].end; ++n)
      for (int i = 0; i < Q; ++i) m += lat.f(i)[n];
    return m;
  });
}

}  // namespace softsand::lbm
