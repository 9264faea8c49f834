#include "lbm/flux.hpp"

#include <algorithm>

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
    // Per cell the 19 populations in direction order, then the cells in order: the
    // direction-outer loop over a block of cells is unit stride and vectorises (a single
    // running sum over every population was one dependent add each: 21% of a
    // heleshaw_paper injection in perf, called for every CSV row).
    return deterministic_sum<double>(runs.size(), [&](std::size_t r) {
      constexpr Index block = 256;
      double cell[block];
      double m = 0;
      for (Index a = runs[r].begin; a < runs[r].end; a += block) {
        const Index len = std::min(block, runs[r].end - a);
        for (Index l = 0; l < len; ++l) cell[l] = post(0, a + l);
        for (int i = 1; i < Q; ++i)
          for (Index l = 0; l < len; ++l) cell[l] += post(i, a + l);
        for (Index l = 0; l < len; ++l) m += cell[l];
      }
      return m;
    });
  });
}

}  // namespace softsand::lbm
