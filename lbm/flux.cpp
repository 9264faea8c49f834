#include "lbm/flux.hpp"

#include "core/parallel.hpp"

namespace softsand::lbm {

namespace {

void add_links(const LinkList& links, std::vector<double>& per_bc) {
  // Fixed-order serial sum: a few 1e5 links at most, and the result must not depend on the
  // thread count. in/out were recorded by the boundary pass of the last step.
  if (links.in.size() != links.size()) return;  // not stepped since finalize
  for (std::size_t l = 0; l < links.size(); ++l) per_bc[links.bc[l]] += links.in[l] - links.out[l];
}

}  // namespace

std::vector<double> boundary_inflow(const Lattice& lat) {
  std::vector<double> per_bc(std::size_t(lat.boundary_count()) + 1, 0.0);
  add_links(lat.wall_links(), per_bc);
  add_links(lat.pressure_links(), per_bc);
  return per_bc;
}

double fluid_mass(const Lattice& lat) {
  const auto& runs = lat.runs();
  return lat.with_storage([&](auto tag) {
    const ConstSlotsOf<typename decltype(tag)::type> post = lat.post_collision<typename decltype(tag)::type>();
    return deterministic_sum<double>(runs.size(), [&](std::size_t r) {
      double m = 0;
      for (Index n = runs[r].begin; n < runs[r].end; ++n)
        for (int i = 0; i < Q; ++i) m += post(i, n);
      return m;
    });
  });
}

}  // namespace softsand::lbm
