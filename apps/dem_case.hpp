#pragma once
// The DEM part of a case file as plain structs: materials, domain, particles, walls, time
// settings and the list of stages. Loaded strictly from YAML (core/config.hpp); every key
// is documented in docs/case_reference.md, generated from this loader.
#include "apps/fluid_case.hpp"
#include "apps/region_spec.hpp"
#include "apps/wall_shapes.hpp"
#include "core/config.hpp"
#include "core/types.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_system.hpp"  // kDefaultMaxOverlapRatio
#include "dem/material.hpp"
#include "dem/region.hpp"
#include "dem/wall.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace softsand::app {

struct DiameterSpec {
  std::string distribution;  // truncated_normal, uniform, fixed
  double mean = 0, sd = 0, min = 0, max = 0, value = 0;
};

struct InsertSpec {
  long long count = 0;
  int type = 0;
  RegionSpec region;
  std::optional<RegionSpec> exclude;  // grains must not touch it
  DiameterSpec diameter;
  double max_packing = 0.3;  // refuse insertions denser than this (they would not fit loosely)
};

struct ParticlesSpec {
  std::optional<InsertSpec> insert;
  std::string file;  // CSV or LIGGGHTS data file
};

struct WallSpec {
  std::string name;
  const WallShapeKind* shape = nullptr;  // its row of apps/wall_shapes.cpp
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ(), u_axis = Vec3::UnitX();
  double half_u = 0, half_v = 0;
  int axis = 2;
  double radius = 0, from = 0, to = 0;
  bool inside = true;
  double side_factor = 1.0;
  int material_type = 0;
  bool fluid_transparent = false;
};

// What a stage does to one named wall (for an octagon: to each of its 8 pistons).
struct WallControl {
  std::string wall;
  dem::WallMotion motion = dem::WallMotion::fixed;
  Vec3 velocity = Vec3::Zero();
  double force = 0;        // servo target (compressive, N)
  double max_speed = 0;    // servo speed limit, m/s
  double gain = 0;         // servo gain, (m/s)/N; 0: max_speed / force (capped: dem/wall.hpp)
  double ramp_time = 0;    // servo: ramp the target from its current value over this time
};

// How a stage ends (`until:`); parsed once by the loader, the stage runner builds one end
// criterion from it (apps/stage_runner.hpp; apps/README.md says how to add a kind).
enum class StageEnd { quiescent, time, strain };
// The case-file word of a kind, for messages ("static", "time", "strain").
std::string_view stage_end_name(StageEnd kind);

struct UntilSpec {
  StageEnd kind = StageEnd::quiescent;
  double time = 0;
  double strain = 0;
  double max_time = 0;          // static: give up (error) after this simulated time
  double ke_per_particle = 0;   // static: mean kinetic energy per particle below this, J
  double force_tolerance = 0.01;  // static: servo walls within this relative error of target
  double min_time = 0.01;         // static: not before this simulated time into the stage
  double strain_wall_gap = 0;   // strain: reference height h (0: measured at stage start)
  // strain: also end once the stress has fallen below (1 - drop) of the peak, at least
  // after_strain past the peak's strain (the post-peak stop of rock mechanics tests).
  struct PostPeak {
    double drop = 0.4, after_strain = 0.01;
  };
  std::optional<PostPeak> post_peak;
};

struct StageSpec {
  std::string name;
  std::optional<double> cohesion_pp, cohesion_pw;  // Pa
  std::vector<WallControl> walls;
  std::vector<std::string> remove_walls;
  std::optional<RegionSpec> keep_inside;  // delete particles outside
  std::string strain_wall;                // wall whose displacement defines strain
  UntilSpec until;
  double output_every = 0;   // s of simulated time between VTK snapshots (0: stage end only)
  double record_every = 0;   // s between CSV rows
  bool checkpoint = true;    // write a checkpoint at the end of the stage
  FluidStageSpec fluid;      // fluid stages: coupled LBM-DEM (apps/fluid_case.hpp)
};

struct TimeSpec {
  std::string mode;       // auto, fixed or adaptive
  double dt = 0;          // fixed step
  std::string policy = "refuse";  // a fixed step above the estimated limit: refuse or warn
  double safety = 1.0;    // multiplies the automatic step
  double skin = 2e-4;
  bool gravity = false;
  double impact_speed = 0.5;  // largest expected relative speed, for the Hertz time
  double expected_overlap = 0;     // typical overlap / mean radius for the time step (0: auto)
  long long adapt_every = 50;      // adaptive: steps between updates of the step
  double max_growth = 1.1;         // adaptive: largest growth factor of the step per update
  double max_overlap_ratio = dem::kDefaultMaxOverlapRatio;  // watchdog: overlap / smaller radius that means a blow-up
  long long watchdog_every = 20;   // steps between full watchdog checks
};

// Coefficients of one pair of material types that replace the mean of the two materials'
// values (grain-grain and grain-wall alike: walls have material types too).
struct PairOverride {
  int a = 0, b = 0;
  std::optional<double> friction, restitution, rolling_friction, cohesion_scale;
};

struct DemCase {
  std::string name;
  unsigned long long seed = 1;
  std::vector<dem::Material> materials;
  dem::ContactLaw contact;                 // the `contact:` section: one law per slot
  double linear_reference_overlap = 0.01;  // normal law linear: kn = Hertz secant at this overlap / R*
  std::vector<PairOverride> pairs;         // the `pairs:` section
  Vec3 domain_lo = Vec3::Zero(), domain_hi = Vec3::Zero();
  std::array<bool, 3> periodic{false, false, false};
  ParticlesSpec particles;
  std::vector<WallSpec> walls;
  TimeSpec time;
  std::vector<StageSpec> stages;
  std::optional<FluidSpec> fluid;  // the `fluid:` section, if any
};

// Reads the whole DEM case and refuses anything unknown or inconsistent.
DemCase load_dem_case(ConfigNode root);

// Reads `key: x|y|z` (an axis of a shape) as 0, 1 or 2.
int read_axis(ConfigNode& n, std::string_view key, std::string_view def);

// The material table of the case: its materials and the parameters of its contact law.
dem::MaterialTable material_table(const DemCase& c);

}  // namespace softsand::app
