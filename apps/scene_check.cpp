// `softsand check`'s report of a built scene: materials, walls, the time step, memory, and
// the steps and run time of each stage from the cost model (apps/cost_model.hpp).
#include "apps/dem_scene.hpp"

#include "apps/cost_model.hpp"
#include "apps/text_format.hpp"

#include <algorithm>
#include <cmath>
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
  double total_steps = 0, seconds = 0, grains_after_cut = grains;
  os << "stages:\n";
  for (const StageSpec& s : case_.stages) {
    double steps = 0;
    std::string how;
    if (s.until.kind == StageEnd::time) {
      steps = s.until.time / dt_;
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
      steps = (v > 0 && h > 0) ? s.until.strain * h / v / dt_ : s.until.max_time / dt_;
      how = "strain " + fmt("%g", s.until.strain) + (v > 0 ? " at " + fmt("%g", v) + " m/s" : "");
    } else {
      steps = s.until.max_time / dt_;
      how = "static (at most " + fmt("%g", s.until.max_time) + " s)";
    }
    total_steps += steps;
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
    const double stage_s = steps * std::min(stage_grains, grains_after_cut) * ns_per_grain_step * 1e-9 / speedup;
    os << "  " << s.name << ": until " << how << ", up to " << fmt("%.3g", steps) << " steps, about "
       << fmt("%.3g", std::min(stage_grains, grains_after_cut)) << " grains, up to " << fmt("%.3g", stage_s) << " s\n";
    seconds += stage_s;
  }
  os << "rough run time on " << th << " thread(s): up to " << fmt("%.3g", seconds) << " s ("
     << fmt("%.2g", seconds / 3600) << " h) if every static stage ran to its max_time; static stages usually end "
     << "far sooner (ucs_small: compaction ~0.2 s, cementation ~0.05 s, relaxation ~0.1 s of simulated time). "
     << "Cost model: " << ns_per_grain_step << " ns per grain-step on one thread, " << fmt("%.1f", speedup)
     << "x on " << th << " threads\n";
  os << fluid_check_report(threads);
  return os.str();
}

}  // namespace softsand::app
