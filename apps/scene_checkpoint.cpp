// DemScene's checkpoint: every entry named (no vector read back by position, no enum as an
// integer), the DEM state once. Format 2; a checkpoint of format 1 (softsand before the
// named fields) is refused by the runner with exit 2 (apps/README.md).
#include "apps/dem_scene.hpp"
#include "apps/fluid_stage.hpp"

#include "core/error.hpp"
#include "dem/state_io.hpp"

#include <algorithm>
#include <array>
#include <sstream>
#include <string_view>
#include <utility>

namespace softsand::app {

namespace {

// The DEM state's entries. A fluid's coupled system saves the DemSystem it borrows under
// this same prefix (coupling/coupled_system.hpp), so with a fluid the scene leaves it to it.
const std::string kDemState = "dem.";

constexpr std::array<std::pair<dem::WallMotion, std::string_view>, 3> kMotionNames{
    {{dem::WallMotion::fixed, "fixed"}, {dem::WallMotion::velocity, "velocity"}, {dem::WallMotion::servo, "servo"}}};

std::string_view motion_name(dem::WallMotion m) {
  for (const auto& [k, name] : kMotionNames)
    if (k == m) return name;
  return "?";
}

dem::WallMotion motion_of(const std::string& name) {
  for (const auto& [k, n] : kMotionNames)
    if (n == name) return k;
  throw InputError("checkpoint: unknown wall motion '" + name + "'");
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

void DemScene::save(Checkpoint& ck) const {
  ck.put_scalar_int("checkpoint_format", kCheckpointFormat);
  if (!fluid_) dem::put_dem_state(ck, kDemState, sys_->state());
  // Scene bookkeeping: which walls still exist (by name), their motion laws, cohesion.
  std::string motion;
  std::vector<double> target, max_speed, gain;
  for (const dem::Wall& w : sys_->walls()) {
    motion.append(motion_name(w.motion)).append("\n");
    target.push_back(w.servo.target_force);
    max_speed.push_back(w.servo.max_speed);
    gain.push_back(w.servo.gain);
  }
  ck.put_text("scene/wall_motion", motion);
  ck.put("scene/servo_target_force", target);
  ck.put("scene/servo_max_speed", max_speed);
  ck.put("scene/servo_gain", gain);
  std::string names;
  for (const auto& [name, ids] : walls_by_name_) {
    names += name + "\n";
    ck.put("scene/walls_by_name/" + name, std::vector<std::int64_t>(ids.begin(), ids.end()));
  }
  ck.put_text("scene/wall_names", names);
  // Cohesion by pair of material types, row-major (i * types + j).
  std::vector<double> pp, pw;
  for (std::size_t i = 0; i < materials_.num_types(); ++i)
    for (std::size_t j = 0; j < materials_.num_types(); ++j) {
      pp.push_back(materials_.pp(i, j).cohesion);
      pw.push_back(materials_.pw(i, j).cohesion);
    }
  ck.put("scene/cohesion_grain_grain", pp);
  ck.put("scene/cohesion_grain_wall", pw);
  ck.put_scalar("scene/dt", dt_);
  ck.put_scalar("scene/dt_current", sys_->settings().dt);  // differs from dt in adaptive mode
  if (adaptive_) ck.put_scalar("scene/dt_adaptive_max", adaptive_->options().dt_max);
  ck.put_scalar("scene/stress_area", stress_area_);
  ck.put_scalar("scene/cut_radius", cut_radius_);
  ck.put("scene/cut_centre", std::vector<double>{cut_centre_.x(), cut_centre_.y(), cut_centre_.z()});
  ck.put_scalar_int("scene/cut_axis", cut_axis_);
  ck.put_scalar_int("scene/vtk_count", vtk_count_);
  ck.put_scalar_int("scene/fluid_vtk_count", fluid_vtk_count_);
  dem::put_bonds(ck, "scene/", bonds_);
  dem::put_bonds(ck, "scene/loading_", loading_bonds_);
  ck.put_scalar_int("fluid/active", fluid_ ? 1 : 0);
  if (fluid_) fluid_->save(ck);  // populations, solid fractions, hydrodynamic forces, pressures, the DEM state
  progress_.save(ck);            // a stage in progress (checkpoint on SIGINT)
}

void DemScene::load(const Checkpoint& ck) {
  create_system();  // walls and settings from the case; particles come from the checkpoint
  // Walls: keep those the checkpoint has, in its order.
  std::map<std::string, std::vector<Index>> by_name;
  for (const std::string& name : lines(ck.text("scene/wall_names"))) {
    const auto& ids = ck.ints("scene/walls_by_name/" + name);
    by_name[name] = std::vector<Index>(ids.begin(), ids.end());
  }
  std::vector<Index> keep;
  for (const auto& [name, ids] : by_name) keep.insert(keep.end(), ids.begin(), ids.end());
  std::vector<Index> all;
  for (const dem::Wall& w : sys_->walls()) all.push_back(w.id);
  for (Index id : all)
    if (std::find(keep.begin(), keep.end(), id) == keep.end()) sys_->remove_wall(id);
  walls_by_name_ = by_name;
  const std::vector<std::string> motion = lines(ck.text("scene/wall_motion"));
  const auto &target = ck.reals("scene/servo_target_force"), &max_speed = ck.reals("scene/servo_max_speed"),
             &gain = ck.reals("scene/servo_gain");
  const std::size_t nw = sys_->walls().size();
  if (motion.size() != nw || target.size() != nw || max_speed.size() != nw || gain.size() != nw)
    throw InputError("checkpoint does not match the case's walls");
  for (std::size_t k = 0; k < nw; ++k) {
    dem::Wall& w = sys_->wall(sys_->walls()[k].id);
    w.motion = motion_of(motion[k]);
    w.servo = dem::ServoParams{target[k], max_speed[k], gain[k]};
  }
  const auto &pp = ck.reals("scene/cohesion_grain_grain"), &pw = ck.reals("scene/cohesion_grain_wall");
  const std::size_t nt = materials_.num_types();
  if (pp.size() != nt * nt || pw.size() != nt * nt) throw InputError("checkpoint does not match the case's materials");
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t j = 0; j < nt; ++j) {
      materials_.set_cohesion(i, j, pp[i * nt + j]);
      materials_.set_wall_cohesion(i, j, pw[i * nt + j]);
    }
  sys_->set_materials(materials_);
  dt_ = ck.scalar("scene/dt");
  sys_->set_time_step(ck.scalar("scene/dt_current"));
  adaptive_.reset();
  if (case_.time.mode == "adaptive") {
    if (!ck.has("scene/dt_adaptive_max"))
      throw InputError("the checkpoint was not written in time.mode adaptive; restart it with the mode it ran in");
    make_adaptive(ck.scalar("scene/dt_adaptive_max"));
  }
  stress_area_ = ck.scalar("scene/stress_area");
  cut_radius_ = ck.scalar("scene/cut_radius");
  const auto& centre = ck.reals("scene/cut_centre");
  cut_centre_ = Vec3(centre.at(0), centre.at(1), centre.at(2));
  cut_axis_ = static_cast<int>(ck.scalar_int("scene/cut_axis"));
  vtk_count_ = static_cast<int>(ck.scalar_int("scene/vtk_count"));

  sys_->set_state(dem::get_dem_state(ck, kDemState));
  fluid_.reset();
  fluid_vtk_count_ = static_cast<int>(ck.scalar_int("scene/fluid_vtk_count"));
  bonds_ = dem::get_bonds(ck, "scene/");
  // (absent from checkpoints written before the loading's own damage was kept)
  loading_bonds_ = ck.has("scene/loading_bonds") ? dem::get_bonds(ck, "scene/loading_") : dem::BondSet{};
  if (ck.scalar_int("fluid/active") == 1) {
    if (!case_.fluid) throw InputError("the checkpoint has a fluid but the case has no fluid section");
    ensure_fluid();  // the same lattice and boundaries (walls are where they were saved)
    fluid_->restore(ck);
  }
  progress_.load(ck);
}

}  // namespace softsand::app
