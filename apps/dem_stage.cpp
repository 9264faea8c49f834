// DemScene's DEM stages: the pieces the stage runner runs them with (the DEM step, the CSV
// series, the stress-strain peak, snapshots, the end criteria of `until:`), and the summary
// entry of a stage.
#include "apps/dem_scene.hpp"

#include "apps/peak_memory.hpp"
#include "apps/plot.hpp"
#include "apps/text_format.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "dem/damage_band.hpp"
#include "dem/measure.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>

namespace softsand::app {

namespace {

// Steps between progress lines and between tests of quiescence (which count contacts).
constexpr Index kCheckEvery = 50;
// A grain belongs to the damage band once it has lost this fraction of the bonds it had when
// the loading began.
constexpr double kBandDamage = 0.5;

class DemStepper : public Stepper {
 public:
  DemStepper(dem::DemSystem& sys, StageProgress& pr, std::optional<dem::AdaptiveTimeStep>& adaptive,
             std::string stage, double expected_span)
      : sys_(sys), pr_(pr), adaptive_(adaptive), stage_(std::move(stage)), expected_span_(expected_span) {}

  // Servo ramps: the target moves linearly to its final value.
  void before_step() override {
    for (const auto& [id, r] : pr_.ramps) {
      const double a = std::clamp((sys_.time() - r.t0) / r.duration, 0.0, 1.0);
      sys_.wall(id).servo.target_force = r.from + a * (r.to - r.from);
    }
  }
  void step() override {
    sys_.step();
    pr_.dt_min = std::min(pr_.dt_min, sys_.settings().dt);
    pr_.dt_max = std::max(pr_.dt_max, sys_.settings().dt);
    if (adaptive_) adaptive_->after_step(sys_);  // the next step's dt, from the contacts now
  }
  double time() const override { return sys_.time(); }
  double step_size() const override { return sys_.settings().dt; }
  void after_step(Index n) override {
    if (n % kCheckEvery == 0) Log::get().progress(stage_, sys_.time() - pr_.t0, expected_span_, n);
  }

 private:
  dem::DemSystem& sys_;
  StageProgress& pr_;
  std::optional<dem::AdaptiveTimeStep>& adaptive_;
  std::string stage_;
  double expected_span_;  // s of simulated time the stage is expected to take (-1: unknown)
};

// Axial strain from the displacement of the strain wall along its own normal (moving into
// the sample compresses), over the reference height.
struct StrainGauge {
  const dem::DemSystem& sys;
  Index wall;
  Vec3 origin, normal;
  double h0;
  double strain() const { return (sys.wall(wall).origin - origin).dot(normal) / h0; }
};

class StrainReached : public EndCriterion {
 public:
  StrainReached(const StrainGauge& g, double target) : gauge_(g), target_(target) {}
  Verdict after_step(const StepInfo&) override {
    return gauge_.strain() >= target_ ? Verdict::end("strain reached") : Verdict{};
  }

 private:
  const StrainGauge& gauge_;
  double target_;
};

// The packing is static: little kinetic energy in the grains in contact and every servo
// on its target, tested every kCheckEvery steps once min_time has passed.
class Quiescent : public EndCriterion {
 public:
  Quiescent(const DemScene& scene, const UntilSpec& u, double t0, std::size_t grains, nlohmann::json& entry)
      : scene_(scene), until_(u), t0_(t0), threshold_(u.ke_per_particle * std::max<std::size_t>(1, grains)),
        entry_(entry) {}
  Verdict after_step(const StepInfo& s) override {
    if (s.n % kCheckEvery != 0 || s.t - t0_ < until_.min_time) return {};
    const DemScene::Quiescence q = scene_.quiescence(until_.ke_per_particle);
    if (q.energy_in_contact < threshold_ && scene_.servos_on_target(until_.force_tolerance)) {
      entry_["free_moving_grains_at_end"] = q.free_moving;
      return Verdict::end("static");
    }
    return {};
  }

 private:
  const DemScene& scene_;
  const UntilSpec& until_;
  double t0_, threshold_;
  nlohmann::json& entry_;
};

// The highest axial stress of any step (the UCS does not depend on record_every), and the
// sample near it: particles_peak.vtp and the broken-bond fraction are taken at the first
// recorded row after the peak rose (or at the stage's end), not at every step of a rising
// curve. In the summary the UCS, where it was reached, and the broken bonds then and at the end.
class PeakRecorder : public Recorder {
 public:
  // snapshot() writes the sample and returns its broken-bond fraction (-1: no bonds).
  PeakRecorder(Index every, std::function<double()> stress, const StrainGauge& g, StressPeak& peak, double t0,
               std::function<double()> snapshot, std::function<double()> broken_now)
      : every_(every), stress_(std::move(stress)), gauge_(g), peak_(peak), t0_(t0), snapshot_(std::move(snapshot)),
        broken_now_(std::move(broken_now)) {}
  void after_step(const StepInfo& s) override {
    const double stress = stress_();
    peak_.rise.add(stress, gauge_.strain());
    if (stress > peak_.stress) {
      peak_.stress = stress, peak_.strain = gauge_.strain(), peak_.time = s.t;
      peak_.snapshot_pending = true;
    }
    if (s.n % every_ == 0) take_pending();
  }
  void finish() override { take_pending(); }
  void summarize(nlohmann::json& entry) const override {
    entry["final_strain"] = gauge_.strain();
    entry["ucs_pa"] = std::max(0.0, peak_.stress);
    entry["strain_at_peak"] = peak_.strain;
    entry["peak_time_s"] = peak_.time - t0_;
    if (!peak_.rise_missing && !peak_.rise.empty()) {
      // The stress the loading started from (the seating load, or what the cut left), and the
      // secant modulus at half the peak (null when the loading started above half the peak).
      entry["initial_stress_pa"] = peak_.rise.initial_stress();
      const double e50 = secant_modulus_e50(peak_.rise, peak_.stress);
      entry["e50_pa"] = e50 > 0 ? nlohmann::json(e50) : nlohmann::json(nullptr);
      if (e50 > 0) entry["strain_at_half_peak"] = peak_.rise.strain_at(0.5 * peak_.stress);
    }
    const double final_broken = broken_now_();
    if (final_broken >= 0) {
      entry["broken_bond_fraction_at_peak"] = peak_.broken_bond_fraction;
      entry["broken_bond_fraction_final"] = final_broken;
    }
  }

 private:
  void take_pending() {
    if (!peak_.snapshot_pending) return;
    peak_.broken_bond_fraction = snapshot_();
    peak_.snapshot_pending = false;
  }
  Index every_;
  std::function<double()> stress_;
  const StrainGauge& gauge_;
  StressPeak& peak_;
  double t0_;
  std::function<double()> snapshot_, broken_now_;
};

// The post-peak stop: the stress has fallen below (1 - drop) of the peak, at least
// after_strain past the peak's strain (the peak recorder runs before the criteria).
class PostPeakDrop : public EndCriterion {
 public:
  PostPeakDrop(const StrainGauge& g, std::function<double()> stress, const StressPeak& peak, UntilSpec::PostPeak rule)
      : gauge_(g), stress_(std::move(stress)), peak_(peak), rule_(rule) {}
  Verdict after_step(const StepInfo&) override {
    if (!(peak_.stress > 0) || gauge_.strain() < peak_.strain + rule_.after_strain) return {};
    return stress_() < (1 - rule_.drop) * peak_.stress ? Verdict::end("post-peak drop") : Verdict{};
  }

 private:
  const StrainGauge& gauge_;
  std::function<double()> stress_;
  const StressPeak& peak_;
  UntilSpec::PostPeak rule_;
};

// The loading's damage in a vertical section at the peak and at the end (damage_<stage>_peak.png,
// damage_<stage>_end.png; mm, height above the origin).
void write_damage_pictures(const std::filesystem::path& dir, const std::string& stage, const StressPeak& peak,
                           const std::vector<double>& end_section, const dem::DamageBand& band,
                           const nlohmann::json& entry) {
  auto picture = [&](const std::vector<double>& sec, const std::string& when, const std::string& note) {
    DiscMapSpec m;
    m.title = "stage " + stage + ", " + when + note;
    m.xlabel = "across the sample (mm)";
    m.ylabel = "height (mm)";
    m.value_label = "bonds broken since the loading began (fraction of the grain's)";
    for (std::size_t i = 0; i + 3 < sec.size(); i += 4) {
      m.x.push_back(1e3 * sec[i]), m.y.push_back(1e3 * sec[i + 1]);
      m.radius.push_back(1e3 * sec[i + 2]), m.value.push_back(sec[i + 3]);
    }
    std::string why;
    if (!write_png_discs(dir / ("damage_" + stage + "_" + when + ".png"), m, &why)) Log::get().warn(why);
  };
  if (!peak.section.empty())
    picture(peak.section, "peak", " (" + fmt("%.4g", entry.value("ucs_pa", 0.0)) + " Pa at " +
                                      fmt("%.3g", 100 * entry.value("strain_at_peak", 0.0)) + "% strain)");
  const std::string band_note = band.planarity > 0
                                    ? "\nband: planarity " + fmt("%.2f", band.planarity) + ", inclination " +
                                          fmt("%.0f", band.inclination_deg) + " deg, " +
                                          std::to_string(band.damaged_grains) + " grains"
                                    : "";
  picture(end_section, "end", " (" + fmt("%.3g", 100 * entry.value("final_strain", 0.0)) + "% strain)" + band_note);
}

}  // namespace

void DemScene::begin_stage(std::size_t k) {
  const StageSpec& s = case_.stages.at(k);
  StageProgress& pr = progress_;
  pr = StageProgress{};
  pr.active = true;
  pr.stage = static_cast<std::int64_t>(k);
  pr.entry["name"] = s.name;
  apply_stage_settings(s, pr.entry);
  sys_->setup();
  pr.t0 = sys_->time();
  pr.peak.time = pr.t0;
  // The strain wall: displacement along its normal over the reference height h0 (the gap
  // to the opposite plane wall, else the extent of the grains along the normal).
  if (!s.strain_wall.empty()) {
    const auto ids = wall_group(s.strain_wall);
    if (ids.size() != 1) throw InputError("stage '" + s.name + "': strain_wall must name a single existing wall");
    pr.strain_wall = ids[0];
    const dem::Wall& w = sys_->wall(pr.strain_wall);
    pr.strain_origin = w.origin;
    for (const dem::Wall& o : sys_->walls())
      if (o.id != w.id && o.shape == dem::WallShape::plane && o.normal.dot(w.normal) < -0.999)
        pr.h0 = std::fabs((o.origin - w.origin).dot(w.normal));
    if (pr.h0 <= 0) {
      double lo = 1e300, hi = -1e300;
      const auto& P = sys_->particles();
      for (std::size_t i = 0; i < P.size(); ++i) {
        const double t = P.x[i].dot(w.normal);
        lo = std::min(lo, t - P.radius[i]);
        hi = std::max(hi, t + P.radius[i]);
      }
      pr.h0 = hi - lo;
    }
    pr.entry["reference_height_m"] = pr.h0;
    // The stress area: the cut cylinder's cross-section; for a sample no stage cut (grains read
    // from a file, say) the grains' own, pi R^2 with R their radius about the loading axis (as
    // the CSV's sample_radius_m). Without it the axial stress and the UCS would read 0.
    if (stress_area_ > 0) {
      pr.entry["stress_area_from"] = "cut";
    } else {
      stress_area_ = std::numbers::pi * std::pow(sample_radius(sys_->wall(pr.strain_wall).normal), 2);
      pr.entry["stress_area_from"] = "sample radius";
    }
    pr.entry["stress_area_m2"] = stress_area_;
    // Bonds already broken before the loading (unloading, the cut): the loading's own
    // damage is the difference.
    if (bonds_.size() > 0) pr.entry["broken_bond_fraction_at_start"] = dem::bond_damage(*sys_, bonds_).fraction();
    loading_bonds_ = dem::intact_bonds(*sys_, bonds_);
  } else if (s.until.kind == StageEnd::strain) {
    throw InputError("stage '" + s.name + "': 'until: strain' needs strain_wall");
  }
}

nlohmann::json DemScene::run_stage(std::size_t k, RunContext& ctx) {
  const StageSpec& s = case_.stages.at(k);
  if (s.fluid.on) return run_fluid_stage(k, ctx);
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_s();
  const Index rebuilds_start = sys_->rebuild_count();
  const bool resuming = progress_.active && progress_.stage == static_cast<std::int64_t>(k);
  if (!resuming) begin_stage(k);
  StageProgress& pr = progress_;
  const Index strain_id = pr.strain_wall;
  const StrainGauge gauge{*sys_, strain_id, pr.strain_origin,
                          strain_id >= 0 ? sys_->wall(strain_id).normal : Vec3::UnitZ(), pr.h0};

  const double t0 = pr.t0;
  const double dt = dt_;
  const double t_end = s.until.kind == StageEnd::time ? t0 + s.until.time : t0 + s.until.max_time;
  const double strain_speed = strain_id >= 0 ? std::fabs(sys_->wall(strain_id).velocity.dot(gauge.normal)) : 0.0;
  const double expected_end = s.until.kind == StageEnd::time ? t_end
                              : (s.until.kind == StageEnd::strain && strain_speed > 0)
                                  ? t0 + s.until.strain * gauge.h0 / strain_speed
                                  : -1.0;
  const double record_dt =
      s.record_every > 0 ? s.record_every : (expected_end > 0 ? (expected_end - t0) / 200.0 : 100 * dt);
  const Index record_every = steps_per(record_dt, dt);
  const Index vtk_every = s.output_every > 0 ? steps_per(s.output_every, dt) : 0;

  // The time series of the stage: with a strain wall the stress-strain curve.
  std::vector<std::string> cols = {"time_s", "kinetic_energy_j"};
  std::vector<std::string> groups;
  for (const auto& [name, ids] : walls_by_name_) {
    groups.push_back(name);
    cols.push_back("load_" + name + "_n");
  }
  if (strain_id >= 0) cols.insert(cols.begin() + 1, {"strain", "axial_stress_pa", "top_force_n"});
  cols.push_back("dt_s");  // the step that led to the row (changes in time.mode adaptive)
  // Where the walls are (a plate's height, the pistons' inradius) and, under a strain wall,
  // the sample's height (the gap the strain is taken over) and radius (its bulging).
  for (const std::string& g : groups) cols.push_back("wall_" + g + "_m");
  if (strain_id >= 0) cols.insert(cols.end(), {"sample_height_m", "sample_radius_m"});
  // How the cement fails: the fraction of the bonds broken (strain stages of a cemented sample).
  const bool with_bonds = strain_id >= 0 && bonds_.size() > 0;
  if (with_bonds) cols.push_back("broken_bond_fraction");
  auto broken_fraction = [this] { return bonds_.size() > 0 ? dem::bond_damage(*sys_, bonds_).fraction() : -1.0; };
  auto axial_stress = [this, strain_id] {
    const double f = sys_->wall(strain_id).normal_load();
    return stress_area_ > 0 ? f / stress_area_ : 0.0;
  };
  CsvRecorder csv(ctx.dir / (strain_id >= 0 ? "stress_strain.csv" : ("stage_" + s.name + ".csv")), cols,
                  record_every, pr.rows, [&](const StepInfo& at) {
                    std::vector<double> row = {at.t - t0};
                    if (strain_id >= 0) row.insert(row.end(), {gauge.strain(), axial_stress(), sys_->wall(strain_id).normal_load()});
                    row.push_back(kinetic_energy());
                    for (const std::string& g : groups) row.push_back(group_load(g));
                    row.push_back(sys_->settings().dt);
                    for (const std::string& g : groups) row.push_back(group_position(g));
                    if (strain_id >= 0) row.insert(row.end(), {gauge.h0 * (1 - gauge.strain()), sample_radius(gauge.normal)});
                    if (with_bonds) row.push_back(broken_fraction());
                    return row;
                  });
  PeakRecorder peak(
      record_every, axial_stress, gauge, pr.peak, t0,
      [&] {
        if (!ctx.dry) write_vtp(ctx.dir / "particles_peak.vtp", particle_polydata());
        if (loading_bonds_.size() > 0) pr.peak.section = damage_section(gauge.normal, loading_damage());
        return broken_fraction();
      },
      broken_fraction);
  SnapshotRecorder vtk(vtk_every, [&] { write_vtk(ctx); });
  std::vector<Recorder*> recorders;
  if (strain_id >= 0) recorders.push_back(&peak);
  recorders.insert(recorders.end(), {&csv, &vtk});

  // The end criteria of `until:`, tested in this order after each step.
  std::vector<std::unique_ptr<EndCriterion>> ends;
  const std::string late = "stage '" + s.name + "' did not reach its end condition (" +
                           std::string(stage_end_name(s.until.kind)) + ") within max_time = " +
                           fmt("%g", s.until.max_time) + " s of simulated time; raise max_time or loosen the criterion";
  switch (s.until.kind) {
    case StageEnd::time:
      ends.push_back(std::make_unique<TimeReached>(t_end));
      break;
    case StageEnd::strain:
      if (s.until.post_peak) ends.push_back(std::make_unique<PostPeakDrop>(gauge, axial_stress, pr.peak, *s.until.post_peak));
      ends.push_back(std::make_unique<StrainReached>(gauge, s.until.strain));
      ends.push_back(std::make_unique<Deadline>(t_end, late));
      break;
    case StageEnd::quiescent:
      ends.push_back(std::make_unique<Quiescent>(*this, s.until, t0, sys_->particles().size(), pr.entry));
      ends.push_back(std::make_unique<Deadline>(t_end, late + " (kinetic_energy_per_grain, force_tolerance)"));
      break;
  }
  std::vector<EndCriterion*> end_ptrs;
  for (const auto& e : ends) end_ptrs.push_back(e.get());

  DemStepper stepper(*sys_, pr, adaptive_, s.name, expected_end > 0 ? expected_end - t0 : -1);
  Index& n = pr.steps;
  const Index n_start = n;
  const std::string reason = run_stage_loop(s.name, n, resuming, stepper, recorders, end_ptrs);

  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::json entry = pr.entry;  // copied after the loop: holds what the loop added
  entry["end_reason"] = reason;
  entry["steps"] = n;
  entry["simulated_time_s"] = sys_->time() - t0;
  entry["wall_time_s"] = wall_s;
  entry["cpu_time_s"] = process_cpu_s() - cpu_start;
  entry["steps_per_s"] = wall_s > 0 ? (n - n_start) / wall_s : 0.0;
  entry["dem_list_rebuilds"] = sys_->rebuild_count() - rebuilds_start;
  entry["dt_min_s"] = pr.dt_max > 0 ? pr.dt_min : sys_->settings().dt;
  entry["dt_max_s"] = pr.dt_max > 0 ? pr.dt_max : sys_->settings().dt;
  entry["measurements"] = measure();
  for (const Recorder* r : recorders) r->summarize(entry);  // the UCS of a strain stage
  entry["grains_lost_total"] = sys_->lost_particles().size();
  // Where the loading's damage localised: grains that lost at least half of the bonds they
  // had when the loading began.
  if (strain_id >= 0 && loading_bonds_.size() > 0) {
    const std::vector<double> d = loading_damage();
    const auto& P = sys_->particles();
    const std::vector<Vec3> x(P.x.begin(), P.x.begin() + static_cast<std::ptrdiff_t>(P.size()));
    const dem::DamageBand band = dem::damage_band(x, d, gauge.normal, kBandDamage);
    if (!ctx.dry) write_damage_pictures(ctx.dir, s.name, pr.peak, damage_section(gauge.normal, d), band, entry);
    entry["damage_band"] = {{"damage_threshold", kBandDamage},
                            {"damaged_grains", band.damaged_grains},
                            {"planarity", band.planarity},
                            {"inclination_deg", band.inclination_deg},
                            {"thickness_m", band.thickness_m},
                            {"normal", {band.normal.x(), band.normal.y(), band.normal.z()}},
                            {"centre_m", {band.centre.x(), band.centre.y(), band.centre.z()}}};
  }
  // The end of a cementation: its contacts are the sample's bonds from here on.
  if (s.cohesion_pp && *s.cohesion_pp > 0) {
    bonds_ = dem::record_bonds(*sys_);
    entry["bonds_recorded"] = bonds_.size();
  }
  Log::get().info("stage " + s.name + ": " + reason + " after " + std::to_string(n) + " steps (" +
                  fmt("%.4g", sys_->time() - t0) + " s simulated, " + fmt("%.1f", wall_s) + " s wall), " +
                  std::to_string(sys_->particles().size()) + " grains");
  progress_ = StageProgress{};
  return entry;
}

}  // namespace softsand::app
