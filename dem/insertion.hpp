#pragma once
// Random sequential insertion of non-overlapping spheres in a region, seeded and
// reproducible (CounterRng: the same seed gives the same packing on any thread count).
// Diameters are drawn first, then placed largest first at uniform random positions that
// lie fully inside the region (and the domain) and overlap no particle already present
// (periodic images included). Each particle gets at most `max_attempts` positions; if one
// does not fit, insertion stops with an InputError naming the region, the solid fraction
// asked for and how many were placed (never an endless loop). Random sequential addition
// saturates near a solid fraction of 0.3-0.38; a request above 0.45 is refused at once.
#include "core/types.hpp"
#include "dem/region.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace softsand::dem {

class DemSystem;

struct SizeDistribution {
  enum class Kind { fixed, uniform, truncated_normal };
  Kind kind = Kind::fixed;
  Real diameter = 1e-3;        // fixed, m
  Real min = 0.9e-3, max = 1.8e-3;  // uniform / truncated normal bounds, m
  Real mean = 1.363e-3, sd = 0.3e-3;  // truncated normal: parameters of the parent normal, m
  static SizeDistribution fixed_diameter(Real d) { SizeDistribution s; s.kind = Kind::fixed; s.diameter = d; return s; }
  static SizeDistribution uniform(Real lo, Real hi) { SizeDistribution s; s.kind = Kind::uniform; s.min = lo; s.max = hi; return s; }
  static SizeDistribution truncated_normal(Real mean, Real sd, Real lo, Real hi) {
    SizeDistribution s; s.kind = Kind::truncated_normal; s.mean = mean; s.sd = sd; s.min = lo; s.max = hi; return s;
  }
  // The paper's sand: [0.9, 1.8] mm, mean 1.363 mm, sd 0.3 mm.
  static SizeDistribution paper() { return truncated_normal(1.363e-3, 0.3e-3, 0.9e-3, 1.8e-3); }
  void validate() const;
  Real max_diameter() const { return kind == Kind::fixed ? diameter : max; }
};

// Diameter number k of the distribution (pure function of seed and k).
Real draw_diameter(const SizeDistribution& d, std::uint64_t seed, std::uint64_t k);

struct InsertionSpec {
  Region region = Region::box(Vec3::Zero(), Vec3::Ones());
  Index count = 0;
  SizeDistribution size;
  int type = 0;
  std::uint64_t seed = 1;
  int max_attempts = 5000;     // positions tried per particle
  Vec3 velocity = Vec3::Zero();
  Real min_gap = 0;            // extra clearance between surfaces, m
  // Spheres must not touch this region (e.g. a central inlet kept free by a cylinder wall:
  // insertion does not test walls, so a grain placed across one would start deep in it).
  std::optional<Region> exclude;
};

// Inserts spec.count particles; returns their ids.
std::vector<Index> insert_particles(DemSystem& s, const InsertionSpec& spec);

}  // namespace softsand::dem
