// Lattice geometry, boundary links, input refusals, checkpoints, thread independence.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "lbm/fields.hpp"
#include "lbm/solver.hpp"

using namespace softsand;
using namespace softsand::lbm;

TEST_CASE("uniform rest state stays at rest in a periodic box") {
  Lattice lat({6, 5, 4});
  Solver s(lat, {CollisionKind::bgk, 0.8});
  s.run(10);
  const auto m = lattice_moments(lat, {0, 0, 0});
  for (std::size_t c = 0; c < m.rho.size(); ++c) {
    CHECK(m.rho[c] == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(std::abs(m.ux[c]) < 1e-15);
  }
}
