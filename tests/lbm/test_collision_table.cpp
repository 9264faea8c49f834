// The collision-operator table: one row per operator, in kind order, each building its own
// operator; names are the only way in from a case file, and an unknown one is refused.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include <set>
#include <string>

#include "core/error.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/stability.hpp"

using namespace softsand;
using namespace softsand::lbm;

TEST_CASE("collision table - a row per operator in kind order - names unique and parsed back") {
  std::set<std::string> names;
  for (std::size_t i = 0; i < collision_table.size(); ++i) {
    const CollisionInfo& row = collision_table[i];
    INFO(row.name);
    CHECK(std::size_t(row.kind) == i);
    CHECK(&collision_info(row.kind) == &row);
    CHECK(names.insert(row.name).second);
    REQUIRE(collision_kind(row.name).has_value());
    CHECK(*collision_kind(row.name) == row.kind);
    CHECK(std::string(to_string(row.kind)) == row.name);
    // the factory builds the row's own operator (its alternative of AnyCollision)
    CHECK(make_collision({row.kind, 0.8, 3.0 / 16.0}).index() == i);
    CHECK(row.max_cell_reynolds > 0);
    CHECK(max_cell_reynolds(row.kind, 0.6) == row.max_cell_reynolds);
  }
  CHECK(collision_names().size() == collision_table.size());
  CHECK(collision_names().front() == "trt");  // the default first, as the key reference lists it
  CHECK_FALSE(collision_kind("lbgk").has_value());
  CHECK_FALSE(collision_kind("").has_value());
  CHECK_FALSE(collision_kind("TRT").has_value());
  CHECK(ghost_damping_collision().damps_ghost_modes);
}

TEST_CASE("collision table - the factory refuses tau <= 1/2 and a bad TRT Lambda") {
  for (const CollisionInfo& row : collision_table) {
    CHECK_THROWS_AS(make_collision({row.kind, 0.5, 3.0 / 16.0}), InputError);
    CHECK_NOTHROW(make_collision({row.kind, 0.5 + 1e-6, 3.0 / 16.0}));
  }
  CHECK_THROWS_AS(make_collision({CollisionKind::trt, 0.8, 0.0}), InputError);
  CHECK_NOTHROW(make_collision({CollisionKind::bgk, 0.8, 0.0}));  // Lambda is TRT's alone
}

TEST_CASE("collision table - the stability report reads its limits from the table") {
  const LbmUnits u = LbmUnits::from_tau(1e-4, 0.52, 1e-6, 1000.0);
  for (const CollisionInfo& row : collision_table) {
    StabilityInput in;
    in.collision = row.kind;
    in.pressure_boundaries = true;
    const StabilityReport r = assess_stability(u, in);
    INFO(row.name << ": " << r.text());
    // tau = 0.52 with pressure boundaries: refused unless the operator damps its ghost modes
    CHECK(r.has(Severity::error) == !row.damps_ghost_modes);
    CHECK((r.text().find("weakly damped ghost modes") != std::string::npos) == (0.52 < row.weak_ghost_damping_below));
  }
}

TEST_SUITE_END();
