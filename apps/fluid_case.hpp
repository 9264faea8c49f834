#pragma once
// The fluid part of a case file (the optional `fluid:` section) as plain structs: fluid
// properties, the lattice, the collision operator, the coupling choices, the fluid
// boundaries and the fracture-area measurement. Stages with `fluid: true` run the
// resolved LBM-DEM coupling (coupling/coupled_system.hpp) on the scene's grains; every
// other stage is plain DEM. A case without a `fluid:` section needs none of this.
#include "apps/region_spec.hpp"
#include "coupling/fracture_area.hpp"
#include "coupling/psm_solid_collision.hpp"
#include "coupling/solid_fraction.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/lattice.hpp"
#include "lbm/stability.hpp"
#include "core/config.hpp"
#include "core/types.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace softsand::app {

// A fluid boundary: faces of the lattice box and/or the cells whose centres lie inside
// (or outside) a region. Later boundaries override earlier ones on shared cells.
struct FluidBoundarySpec {
  std::string name;
  lbm::BoundaryKind kind = lbm::BoundaryKind::no_slip;  // no_slip or pressure, parsed once at input
  double pressure = 0;          // Pa, gauge (pressure boundaries)
  bool extrapolate_velocity = false;
  std::vector<lbm::Face> faces;      // x_min ... z_max
  std::optional<RegionSpec> inside;  // cells with centre inside
  std::optional<RegionSpec> outside; // cells with centre outside
  std::vector<std::string> behind_walls;  // cells behind any of these plane/rectangle
                                          // walls (where they were when the fluid starts)
};

// The seed paper's fracture measurement (after Gago & King): a grid over the cell, the
// slice `slice` of it, cells covered less than fluid_below are fluid, clusters of more
// than min_cluster such cells count as open (fracture).
struct FractureSpec {
  coupling::FractureGrid grid;  // box, cells, slice, threshold, cluster size, connectivity
  int image_scale = 2;          // PNG pixels per cell
};

struct FluidSpec {
  double density = 1000;   // kg/m^3
  double viscosity = 1e-3; // Pa s, dynamic
  double dx = 0;           // m
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // lattice box
  std::array<int, 3> cells{0, 0, 0};
  lbm::CollisionKind collision = lbm::CollisionKind::trt;  // kinds parsed once, at input
  lbm::Precision precision = lbm::Precision::double_precision;  // population storage
  double trt_lambda = 3.0 / 16.0;
  double tau = 0;          // set from `tau`, or from `dt`
  double dt = 0;           // s
  coupling::Weighting weighting = coupling::Weighting::noble_torczynski;
  coupling::SolidCollision solid_collision = coupling::SolidCollision::nonequilibrium_bounce_back;
  bool relax_fully_covered = true;  // fully_covered: relax_stress (CouplingOptions)
  int samples = 6;
  double remap_distance = 0.05;  // cells a grain moves before its cover is recomputed
  int dem_substeps = 0;    // 0: the smallest N with dt_lbm / N <= the scene's DEM step
  lbm::StabilityPolicy stability = lbm::StabilityPolicy::refuse;
  double expected_velocity = 0;  // m/s, for the stability report (0: Bernoulli bound)
  long long check_every = 50;    // LBM steps between watchdog scans
  std::vector<FluidBoundarySpec> boundaries;
  std::optional<FractureSpec> fracture;
};

// What a fluid stage changes: pressures of named boundaries (optionally ramped).
struct PressureControl {
  std::string boundary;
  double pressure = 0;   // Pa
  double ramp_time = 0;  // s: ramp from the current value
};

struct FluidStageSpec {
  bool on = false;
  std::vector<PressureControl> pressures;
  bool freeze_grains = false;  // fluid only (grains held still, forces still summed)
  double slice_every = 0;      // s between fracture measurements and slice images (0: CSV rows)
};

// Reads `fluid:` from the case root (nullopt when absent). domain_lo/hi give the default
// lattice box; wall_names the walls a boundary may sit behind.
std::optional<FluidSpec> load_fluid_spec(ConfigNode& root, const Vec3& domain_lo, const Vec3& domain_hi,
                                         const std::vector<std::string>& wall_names);

// Reads the fluid keys of one stage (`fluid`, `pressures`, `freeze_grains`); boundary
// names are checked against the fluid section.
FluidStageSpec read_fluid_stage(ConfigNode& stage, const std::optional<FluidSpec>& fluid);

}  // namespace softsand::app
