#pragma once
// The collision operators by kind: the one table every user reads. The solver and the
// coupling build their operator from it (make_collision), the stability report takes its
// limits, the case file its names (parsed once into a CollisionKind), verify its list.
//
// To add an operator: write its struct in collision.hpp (template <bool Forced> void
// collide(Cell&) const), then here add its CollisionKind value, its alternative of
// AnyCollision and its row of collision_table (same order in all three; a static_assert
// and tests/lbm check it). Nothing else names an operator.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "lbm/collision.hpp"

namespace softsand::lbm {

// Table order (the order a case file's key lists them in, the default first).
enum class CollisionKind { trt, bgk, regularized };

using AnyCollision = std::variant<Trt, Bgk, Regularized>;

struct CollisionParams {
  CollisionKind kind = CollisionKind::trt;
  double tau = 0.8;                // relaxation time: nu = (tau - 1/2)/3 (lattice)
  double trt_lambda = 3.0 / 16.0;  // TRT magic parameter
};

struct CollisionInfo {
  CollisionKind kind;
  const char* name;  // the word a case file selects it by
  // The operator for validated parameters (tau > 1/2 is checked by make_collision).
  AnyCollision (*make)(const CollisionParams&);
  // Largest cell Reynolds number u dx / nu at which it stayed bounded in the stiff test of
  // tests/lbm/test_taylor_green.cpp (tau = 0.5 + 1e-4, 3-D Taylor-Green, 24^3: BGK and TRT
  // bounded at 90, caught at 300 and 1500; regularized bounded at 300 and 1500). Larger tau
  // only lowers Re_cell at a given speed, so the limit is applied as it is.
  double max_cell_reynolds;
  // Damps the ghost modes as tau -> 1/2 (regularized: all reset every step); the low-tau
  // advice points to such an operator, and only these passed the low-tau Hele-Shaw test
  // with pressure boundaries.
  bool damps_ghost_modes;
  // Below this tau the report warns of weakly damped ghost modes (0: no warning).
  double weak_ghost_damping_below;
  // Keeps half-way bounce-back walls in place at any tau (TRT with Lambda = 3/16).
  bool walls_in_place;
};

namespace collision_detail {
inline AnyCollision make_bgk(const CollisionParams& p) { return Bgk(p.tau); }
inline AnyCollision make_trt(const CollisionParams& p) {
  if (!(p.trt_lambda > 0) || !std::isfinite(p.trt_lambda))
    throw InputError("TRT magic parameter Lambda must be > 0 (3/16 or 1/4 are usual)");
  return Trt(p.tau, p.trt_lambda);
}
inline AnyCollision make_regularized(const CollisionParams& p) { return Regularized(p.tau); }
}  // namespace collision_detail

inline constexpr std::array<CollisionInfo, 3> collision_table = {{
    // kind, name, factory, max Re_cell, damps ghost modes, weak damping below tau, walls in place
    {CollisionKind::trt, "trt", collision_detail::make_trt, 100.0, false, 0.0, true},
    {CollisionKind::bgk, "bgk", collision_detail::make_bgk, 100.0, false, 0.55, false},
    {CollisionKind::regularized, "regularized", collision_detail::make_regularized, 1500.0, true, 0.0, false},
}};
static_assert(collision_table.size() == std::variant_size_v<AnyCollision>,
              "one table row per AnyCollision alternative");

inline const CollisionInfo& collision_info(CollisionKind kind) { return collision_table.at(std::size_t(kind)); }
inline const char* to_string(CollisionKind kind) { return collision_info(kind).name; }

// The kind named `name`; nullopt when no row has that name.
inline std::optional<CollisionKind> collision_kind(std::string_view name) {
  for (const CollisionInfo& c : collision_table)
    if (name == c.name) return c.kind;
  return std::nullopt;
}

// Every operator's name, in table order (the choices of a case file's key).
inline std::vector<std::string> collision_names() {
  std::vector<std::string> out;
  for (const CollisionInfo& c : collision_table) out.emplace_back(c.name);
  return out;
}

// The first operator that damps the ghost modes (what the low-tau advice recommends).
inline const CollisionInfo& ghost_damping_collision() {
  for (const CollisionInfo& c : collision_table)
    if (c.damps_ghost_modes) return c;
  return collision_table.back();
}

// The operator of p; InputError for tau <= 1/2 or an invalid operator parameter.
AnyCollision make_collision(const CollisionParams& p);

}  // namespace softsand::lbm
