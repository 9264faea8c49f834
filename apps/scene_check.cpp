// `softsand check`'s report of a built scene: materials, walls, the time step, memory, and
// the steps and run time of each stage from the cost model (apps/cost_model.hpp).
#include "apps/dem_scene.hpp"

#include "apps/cost_model.hpp"
#include "apps/text_format.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace softsand::app {

std::string DemScene::check_report(int threads) const {
  std::ostringstream os;
  const auto& P = sys_->particles();
  os << "grains: " << P.size() << " (" << case_.materials.size() << " material type(s))\n";
  for (std::size_t t = 0; t < case_.materials.size(); ++t) {
    const dem::Material& m = case_.materials[t];
    os << "  material " << t << ": density " << m.density << " kg/m^3, Y " << m.young << " Pa, nu " << m.poisson
       << ", mu " << m.friction << ", e " << m.restitution << "\n";
  }
  os << "walls: " << sys_->walls().size() << " (";
  bool first = true;
  for (const auto& [name, ids] : walls_by_name_) os << (first ? "" : ", ") << name << " x" << ids.size(), first = false;
  os << ")\n";
  os << dt_report_ << "\n";
  const double bytes = static_cast<double>(sys_->bytes());
  os << "memory now: " << fmt("%.1f", bytes / 1048576.0) << " MiB ("
     << fmt("%.0f", P.empty() ? 0.0 : bytes / P.size()) << " bytes per grain; contact lists grow as the pack densifies, "
     << "about 700 bytes per grain in a dense pack)\n";
  const double ns_per_grain_step = cost_model::kDemNsPerGrainStep;
  const int th = threads > 0 ? threads : 2;
  const double speedup = th == 1 ? 1.0 : cost_model::kParallelEfficiency * th;
  const double grains = static_cast<double>(P.size());
  double total_steps = 0, expected_total_steps = 0, seconds = 0, expected_seconds = 0, grains_after_cut = grains;
  // The octagon's pistons travel once, in the first static stage that servos them: from their
  // inradius to the one that holds the grains at a compacted packing fraction over the
  // insertion region's height.
  bool pistons_placed = false;
  auto piston_travel = [&](const std::string& wall) -> double {
    const WallSpec* oct = nullptr;
    for (const WallSpec& w : case_.walls)
      if (w.name == wall && w.shape && w.shape->name == "octagon") oct = &w;
    if (!oct || !case_.particles.insert) return 0.0;
    const RegionSpec& in = case_.particles.insert->region;
    const double h = in.kind == RegionSpec::Kind::box ? in.hi[oct->axis] - in.lo[oct->axis] : in.to - in.from;
    double solid = 0;
    for (double r : P.radius) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double area_per_r2 = 8.0 * std::tan(std::numbers::pi / 8.0);  // octagon area / inradius^2
    if (!(h > 0)) return 0.0;
    return std::max(0.0, oct->radius - std::sqrt(solid / (cost_model::kCompactedPacking * area_per_r2 * h)));
  };
  os << "stages:\n";
  double ch = 0;  // the grains' cohesion in effect (a stage's setting holds until the next one)
  for (std::size_t t = 0; t < materials_.num_types(); ++t) ch = std::max(ch, materials_.pp(t, t).cohesion);
  for (const StageSpec& s : case_.stages) {
    double steps = 0, expected_steps = -1;
    std::string how;
    if (s.cohesion_pp) ch = *s.cohesion_pp;
    const double dt = expected_adaptive_step(s, ch);  // in fixed and auto mode the step itself
    if (s.until.kind == StageEnd::time) {
      steps = s.until.time / dt;
      how = "time " + fmt("%g", s.until.time) + " s";
    } else if (s.until.kind == StageEnd::strain) {
      double v = 0;
      for (const WallControl& c : s.walls)
        if (c.wall == s.strain_wall && c.motion == dem::WallMotion::velocity) v = c.velocity.norm();
      double h = 0;
      for (const WallSpec& a : case_.walls)
        for (const WallSpec& b : case_.walls)
          if (a.shape->infinite_plane && b.shape->infinite_plane && a.normal.normalized().dot(b.normal.normalized()) < -0.999)
            h = std::max(h, std::fabs((a.point - b.point).dot(a.normal.normalized())));
      steps = (v > 0 && h > 0) ? s.until.strain * h / v / dt : s.until.max_time / dt;
      how = "strain " + fmt("%g", s.until.strain) + (v > 0 ? " at " + fmt("%g", v) + " m/s" : "");
    } else {
      steps = s.until.max_time / dt;
      how = "static (at most " + fmt("%g", s.until.max_time) + " s)";
      double t = cost_model::kSettleTime;
      bool travelling = false;
      if (!pistons_placed)
        for (const WallControl& c : s.walls) {
          const double travel = c.motion == dem::WallMotion::servo ? piston_travel(c.wall) : 0.0;
          if (travel > 0) {
            const double approach = cost_model::kServoApproach * travel / c.max_speed;
            travelling = approach > t;
            t = std::max(t, approach);
            pistons_placed = true;
          }
        }
      // While the pistons travel the pack is loose and the adaptive step stays at its upper
      // end (ucs_small: 37-40k compaction steps measured, 29.5k at the upper end, 65k at the
      // step of the pistons' final stress).
      const double dt_expected = adaptive_ && travelling ? adaptive_->options().dt_max : dt;
      expected_steps = std::min(steps, t / dt_expected);
    }
    if (expected_steps < 0) expected_steps = steps;
    total_steps += steps;
    expected_total_steps += expected_steps;
    // Grains left after a cut: the cylinder's share of the grains' region.
    double stage_grains = grains;
    if (s.keep_inside && s.keep_inside->kind == RegionSpec::Kind::cylinder && case_.particles.insert) {
      const RegionSpec& in = case_.particles.insert->region;
      const dem::Region all = in.build();
      // Only the part of the cylinder at the grains' height keeps grains: clip it to the
      // insertion region along its axis (ucs_small's 72 mm cut of a 40 mm pack counted
      // every grain, 8.8e3, where the run keeps ~6.2e3).
      RegionSpec cut = *s.keep_inside;
      const double in_lo = in.kind == RegionSpec::Kind::box ? in.lo[cut.axis] : in.from;
      const double in_hi = in.kind == RegionSpec::Kind::box ? in.hi[cut.axis] : in.to;
      const double lo = std::max(cut.from, in_lo), hi = std::min(cut.to, in_hi);
      if ((in.kind == RegionSpec::Kind::box || in.axis == cut.axis) && hi > lo) {
        cut.from = lo;
        cut.to = hi;
      }
      const dem::Region kept = cut.build();
      stage_grains = grains * std::min(1.0, kept.volume() / all.volume() * cost_model::kCompaction);
    }
    grains_after_cut = std::min(grains_after_cut, stage_grains);
    const double s_per_step = std::min(stage_grains, grains_after_cut) * ns_per_grain_step * 1e-9 / speedup;
    const double stage_s = steps * s_per_step, expected_s = expected_steps * s_per_step;
    os << "  " << s.name << ": until " << how << ", up to " << fmt("%.3g", steps) << " steps";
    if (adaptive_) os << " at dt " << fmt("%.3g", dt) << " s";
    if (expected_steps < steps) os << " (expected " << fmt("%.3g", expected_steps) << ")";
    os << ", about " << fmt("%.3g", std::min(stage_grains, grains_after_cut)) << " grains, up to "
       << fmt("%.3g", stage_s) << " s";
    if (expected_steps < steps) os << " (expected " << fmt("%.3g", expected_s) << " s)";
    os << "\n";
    seconds += stage_s;
    expected_seconds += expected_s;
  }
  os << "steps: expected " << fmt("%.3g", expected_total_steps) << " in all, up to " << fmt("%.3g", total_steps)
     << "\n";
  os << "rough run time on " << th << " thread(s): expected " << fmt("%.3g", expected_seconds) << " s ("
     << fmt("%.2g", expected_seconds / 60) << " min), up to " << fmt("%.3g", seconds) << " s ("
     << fmt("%.2g", seconds / 3600) << " h) if every static stage ran to its max_time. Expected: a static stage "
     << "settles in " << cost_model::kSettleTime << " s of simulated time, or its octagon pistons travel to a "
     << "packing fraction of " << cost_model::kCompactedPacking << " at max_speed / " << cost_model::kServoApproach
     << " (both measured on ucs_small). Cost model: " << ns_per_grain_step << " ns per grain-step on one thread, "
     << fmt("%.1f", speedup) << "x on " << th << " threads\n";
  os << fluid_check_report(threads);
  return os.str();
}

}  // namespace softsand::app
