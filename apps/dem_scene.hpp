#pragma once
// A scene built from a case: the DemSystem, its named walls, the time step, and what the
// stages change on it (cohesion, wall motion laws, removed walls, the cut sample). Its
// stages run through the stage runner (apps/stage_runner.hpp): DEM stages are assembled in
// apps/dem_stage.cpp, fluid stages in apps/fluid_scene_stage.cpp; the checkpoint is
// apps/scene_checkpoint.cpp, `check`'s report apps/scene_check.cpp.
#include "apps/dem_case.hpp"
#include "apps/run_context.hpp"
#include "apps/stage_progress.hpp"
#include "apps/stage_runner.hpp"
#include "core/checkpoint.hpp"
#include "dem/bonds.hpp"
#include "dem/dem_system.hpp"
#include "dem/time_step.hpp"

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace softsand::app {

class FluidStage;  // apps/fluid_stage.hpp

class DemScene {
 public:
  explicit DemScene(DemCase c);
  ~DemScene();

  // Inserts or reads the grains and creates the walls.
  void build();
  // Text of `softsand check`: time step analysis, sizes, stages, estimates. Needs build().
  // (apps/scene_check.cpp)
  std::string check_report(int threads) const;
  // Runs stage k to its end condition; returns its summary entry.
  nlohmann::json run_stage(std::size_t k, RunContext& ctx);
  std::size_t stage_count() const { return case_.stages.size(); }
  // Whether a stage is in progress (a checkpoint now resumes it mid-stage).
  bool stage_active() const { return progress_.active; }
  const DemCase& spec() const { return case_; }

  // Complete state (particles, contacts, walls and their servo state, stage bookkeeping),
  // in checkpoint format kCheckpointFormat (apps/scene_checkpoint.cpp).
  static constexpr std::int64_t kCheckpointFormat = 2;
  void save(Checkpoint& ck) const;
  void load(const Checkpoint& ck);

  // Writes particles and walls to the VTK series at the current time.
  void write_vtk(RunContext& ctx);
  PolyData particle_polydata() const;

  dem::DemSystem& system() { return *sys_; }
  double dt() const { return dt_; }
  std::string dt_report() const { return dt_report_; }

  // Measures of the scene now (the stages' recorders and end criteria use them).
  std::vector<Index> wall_group(const std::string& name) const;
  double group_load(const std::string& name) const;  // summed compressive load, N
  // Where a wall group is, m: a single flat wall's coordinate along its normal's axis (a
  // plate's height), a group of flat walls' mean distance from their centre (an octagon's
  // inradius), a cylinder's radius.
  double group_position(const std::string& name) const;
  // The radius of the grains as a cylinder about `axis` through their centroid: sqrt(2 <rho^2>)
  // of the centres plus the mean grain radius (exact for a uniformly filled cylinder; it grows
  // with the sample's bulging).
  double sample_radius(const Vec3& axis) const;
  // The grains within a mean diameter of the vertical plane through the sample's centroid that
  // contains `axis` (and the first world axis not along it): 4 values per grain, the
  // coordinate across the sample and along -axis (height), the radius, and its `damage`
  // (one value per grain, in the system's order).
  std::vector<double> damage_section(const Vec3& axis, const std::vector<double>& damage) const;
  // Per grain, the fraction of the bonds intact when the loading began that are broken now.
  std::vector<double> loading_damage() const;
  double kinetic_energy() const;
  struct Quiescence {
    double energy_in_contact = 0;  // J, grains touching a grain or a wall
    std::size_t free_moving = 0;   // grains with no contact and more than the per-grain threshold
  };
  Quiescence quiescence(double grain_threshold) const;
  // Every servo wall holds its target within tolerance, and no servo ramp is still running.
  bool servos_on_target(double tolerance) const;
  nlohmann::json measure() const;

 private:
  void create_system();  // the DemSystem with the case's walls, no grains
  void make_adaptive(double dt_max);  // time.mode adaptive, with the case's settings
  // Fluid stages (apps/fluid_scene_stage.cpp): the coupled LBM-DEM run of stage k, the
  // fluid built on first use, and the fluid part of `check`.
  nlohmann::json run_fluid_stage(std::size_t k, RunContext& ctx);
  void ensure_fluid();
  std::string fluid_check_report(int threads) const;
  std::vector<double> stage_pressures() const;
  void write_fluid_vtk(RunContext& ctx);
  double expected_overlap_ratio() const;  // typical overlap / mean radius, for the time step
  double servo_stress(const StageSpec& st) const;  // Pa, the largest of the stage's servo walls
  double mean_grain_radius() const;                // m, inserted or loaded (0: none yet)
  // m, the contact law's equilibrium overlap of two grains of radius r under cohesion ch and
  // a confining stress p (a force p (2r)^2); InputError if no overlap below r balances them.
  double equilibrium_overlap(double ch, double p, double r) const;
  // s, the step `check` expects of time.mode adaptive in stage st with cohesion ch in effect.
  double expected_adaptive_step(const StageSpec& st, double ch) const;
  void apply_stage_settings(const StageSpec& s, nlohmann::json& entry);
  void apply_cohesion(std::optional<double> pp, std::optional<double> pw);
  void begin_stage(std::size_t k);

  DemCase case_;
  std::unique_ptr<dem::DemSystem> sys_;
  dem::MaterialTable materials_;
  std::map<std::string, std::vector<Index>> walls_by_name_;
  double dt_ = 0;  // the step of fixed and auto mode; adaptive mode: the starting step
  std::string dt_report_;
  dem::TimeStepOptions step_options_;        // the time step's options (overlap aside)
  std::pair<double, double> step_radii_;     // m, smallest and mean radius it was sized for
  std::optional<dem::AdaptiveTimeStep> adaptive_;  // time.mode adaptive
  double stress_area_ = 0;  // m^2, cross-section of the last cylinder cut
  double cut_radius_ = 0;   // m, that cylinder (0: no cut yet)
  Vec3 cut_centre_ = Vec3::Zero();
  int cut_axis_ = 2;
  int vtk_count_ = 0;
  StageProgress progress_;  // the stage being run (a checkpoint on SIGINT resumes it)
  std::unique_ptr<FluidStage> fluid_;  // built when the first fluid stage starts
  int fluid_vtk_count_ = 0;
  // The cemented bonds: the contacts touching at the end of the last stage that set a
  // grain-grain cohesion above zero (dem/bonds.hpp); empty before any cementation.
  dem::BondSet bonds_;
  // The bonds intact when the current strain stage began: their breaking is the loading's own
  // damage (where it localises: dem/damage_band.hpp). Set when a strain stage begins.
  dem::BondSet loading_bonds_;
};

}  // namespace softsand::app
