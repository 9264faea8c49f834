#include "apps/dem_scene.hpp"

#include "apps/fluid_stage.hpp"

#include "apps/text_format.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/signals.hpp"
#include "core/table.hpp"
#include "dem/fields.hpp"
#include "dem/insertion.hpp"
#include "dem/measure.hpp"
#include "dem/particle_io.hpp"
#include "dem/state_io.hpp"
#include "dem/time_step.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace softsand::app {

namespace {


dem::SizeDistribution size_distribution(const DiameterSpec& d) {
  if (d.distribution == "fixed") return dem::SizeDistribution::fixed_diameter(d.value);
  if (d.distribution == "uniform") return dem::SizeDistribution::uniform(d.min, d.max);
  return dem::SizeDistribution::truncated_normal(d.mean, d.sd, d.min, d.max);
}

// Radius range of what the case will hold (for the time step before grains exist).
std::pair<double, double> radius_range(const DemCase& c) {
  if (c.particles.insert) {
    const DiameterSpec& d = c.particles.insert->diameter;
    return {0.5 * d.min, 0.5 * (d.distribution == "truncated_normal" ? d.mean : 0.5 * (d.min + d.max))};
  }
  return {0, 0};
}

}  // namespace

DemScene::DemScene(DemCase c) : case_(std::move(c)), materials_(material_table(case_)) {}
DemScene::~DemScene() = default;

void DemScene::create_system() {
  dem::Domain domain;
  domain.lo = case_.domain_lo;
  domain.hi = case_.domain_hi;
  domain.periodic = case_.periodic;
  dem::DemSettings settings;
  settings.contact = case_.contact;
  settings.skin = case_.time.skin;
  settings.gravity = case_.time.gravity;
  settings.max_overlap_ratio = case_.time.max_overlap_ratio;
  settings.watchdog_every = static_cast<int>(case_.time.watchdog_every);
  sys_ = std::make_unique<dem::DemSystem>(domain, materials_, settings);

  for (const WallSpec& w : case_.walls) {
    std::vector<dem::Wall> made;
    if (w.kind == "plane") {
      made.push_back(dem::Wall::plane(w.point, w.normal));
    } else if (w.kind == "rectangle") {
      made.push_back(dem::Wall::rectangle(w.point, w.normal, w.u_axis, w.half_u, w.half_v));
    } else if (w.kind == "cylinder") {
      Vec3 p = w.point;
      p[w.axis] = 0.0;
      made.push_back(dem::Wall::cylinder(p, Vec3::Unit(w.axis), w.radius, w.inside, w.from, w.to));
    } else {
      Vec3 centre = w.point;
      centre[w.axis] = 0.5 * (w.from + w.to);
      made = dem::octagon_pistons(centre, w.axis, w.radius, 0.5 * (w.to - w.from), w.side_factor);
    }
    for (std::size_t k = 0; k < made.size(); ++k) {
      dem::Wall& m = made[k];
      m.name = made.size() > 1 ? w.name + std::to_string(k) : w.name;
      m.material_type = w.material_type;
      m.fluid_transparent = w.fluid_transparent;
      walls_by_name_[w.name].push_back(sys_->add_wall(m));
    }
  }
}

double DemScene::expected_overlap_ratio() const {
  // The contact stiffness grows with the overlap (Hertz: with its square root), so the stable
  // time step falls as the overlaps deepen. Two things deepen them: cohesion pulls a contact
  // to the overlap where the normal force equals Ch A (Hertz: delta / R* ~ (3 pi Ch / (2 Y*))^2
  // = 0.076 for the paper's Y = 1e7 Pa and Ch = 3e5 Pa), and the confining stress p of servo
  // walls adds a force of about p d^2 per contact. A step sized for 1% overlaps blew up at
  // both (seen: ucs_small at Ch = 3e5 Pa, and the miniature sample at 30-65 kPa). The
  // estimate is the law's equilibrium overlap (dem::equilibrium_overlap) under p d^2 and the
  // largest cohesion of any stage for two mean grains, with a margin of 1.5.
  if (case_.time.expected_overlap > 0) return case_.time.expected_overlap;
  double ch = 0, p = 0;
  for (const StageSpec& st : case_.stages) {
    if (st.cohesion_pp) ch = std::max(ch, *st.cohesion_pp);
    for (const WallControl& c : st.walls) {
      if (c.motion != "servo") continue;
      for (const WallSpec& w : case_.walls) {
        if (w.name != c.wall) continue;
        double area = 0;
        if (w.kind == "rectangle") area = 4 * w.half_u * w.half_v;
        // Octagon pistons: the face at the compacted size (about 2/3 of the initial inradius).
        if (w.kind == "octagon")
          area = 2 * (2.0 / 3.0) * w.radius * std::tan(std::numbers::pi / 8) * w.side_factor * (w.to - w.from);
        if (area > 0) p = std::max(p, c.force / area);
      }
    }
  }
  double r = 0;
  if (case_.particles.insert) r = 0.5 * case_.particles.insert->diameter.mean;
  else if (sys_) r = dem::radius_stats(sys_->particles().radius).mean;
  double ratio = 0.01;
  if (r <= 0) return ratio;
  if (case_.contact.normal == 0) {
    // Hertz: the small-overlap lens A = 2 pi R* d, kept as it was so that the automatic step
    // of existing cases stays bit for bit (dem::equilibrium_overlap's exact lens moves it by
    // 1e-3 relative, which changes chaotic results such as heleshaw_mini's opened cells).
    for (const dem::Material& m : case_.materials) {
      const double y_eff = m.young / (2.0 * (1.0 - m.poisson * m.poisson));
      const double r_eff = 0.5 * r;
      const double f_p = p * 4 * r * r;
      auto excess = [&](double d) {
        return (4.0 / 3.0) * y_eff * std::sqrt(r_eff) * std::pow(d, 1.5) - ch * 2 * std::numbers::pi * r_eff * d - f_p;
      };
      double lo = 0, hi = r;
      if (excess(hi) < 0) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "cohesion Ch = %g Pa with a confining stress of %g Pa is too strong for Young's modulus %g "
                      "Pa: Hertz repulsion cannot balance it at any overlap below the grain radius (grains would "
                      "fuse and blow apart); keep Ch below about %g Pa (or raise Y)",
                      ch, p, m.young, y_eff * 2 / (3 * std::numbers::pi) * std::sqrt(0.5) * 0.9);
        throw InputError(buf);
      }
      for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) < 0 ? lo : hi) = mid;
      }
      ratio = std::max(ratio, 1.5 * hi / r);
    }
    return std::min(ratio, 0.3);
  }
  for (std::size_t t = 0; t < materials_.num_types(); ++t) {
    dem::PairCoeffs c = materials_.pp(t, t);
    c.cohesion = ch;
    const std::optional<double> d = dem::equilibrium_overlap(case_.contact, c, r, r, p * 4 * r * r, r);
    if (!d) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "cohesion Ch = %g Pa with a confining stress of %g Pa is too strong for Young's modulus %g "
                    "Pa: the %s repulsion cannot balance it at any overlap below the grain radius (grains would "
                    "fuse and blow apart); lower Ch (or raise Y)",
                    ch, p, materials_.material(t).young, dem::describe(case_.contact).c_str());
      throw InputError(buf);
    }
    ratio = std::max(ratio, 1.5 * *d / r);
  }
  return std::min(ratio, 0.3);
}

void DemScene::build() {
  create_system();
  if (case_.particles.insert) {
    const InsertSpec& is = *case_.particles.insert;
    dem::InsertionSpec spec;
    spec.region = is.region.build();
    if (is.exclude) spec.exclude = is.exclude->build();
    spec.count = is.count;
    spec.size = size_distribution(is.diameter);
    spec.type = is.type;
    spec.seed = case_.seed;
    dem::insert_particles(*sys_, spec);
  } else {
    const std::string& f = case_.particles.file;
    const bool csv = f.size() > 4 && f.substr(f.size() - 4) == ".csv";
    if (csv) {
      dem::add_particles(*sys_, dem::read_particles_csv(f));
    } else {
      dem::add_particles(*sys_, dem::read_liggghts_data(f).atoms);
    }
  }

  // Time step: fixed for the whole run, so that every stage and a restart see the same dt.
  const bool none = sys_->particles().empty();
  const dem::RadiusStats rs = dem::radius_stats(sys_->particles().radius);
  const double r_min = none ? radius_range(case_).first : rs.min;
  const double r_mean = none ? radius_range(case_).second : rs.mean;
  dem::TimeStepOptions opt;
  opt.impact_speed = case_.time.impact_speed;
  opt.safety = 0.7 * case_.time.safety;
  opt.overlap_ratio = expected_overlap_ratio();
  opt.contact = case_.contact;
  dem::TimeStepReport rep = dem::recommend_time_step(materials_, r_min, r_mean, opt);
  std::string warning;
  if (case_.time.mode == "fixed") {
    dt_ = case_.time.dt;
    const dem::StepLimitPolicy policy =
        case_.time.policy == "warn" ? dem::StepLimitPolicy::warn : dem::StepLimitPolicy::refuse;
    try {
      warning = dem::check_time_step(dt_, rep, policy);  // refuses a dt above the stability limit
    } catch (const InputError& e) {
      // How to change the limit's assumptions, in the case file's words.
      throw InputError(std::string(e.what()) + "\nTo run this scene: if its overlaps are smaller, lower "
                       "time.expected_overlap (now " + fmt("%.3g", opt.overlap_ratio) + "; 0 derives it from the "
                       "largest cohesion and servo stress of the stages); or use time.mode: auto (the recommended "
                       "step) or time.mode: adaptive (the step taken from the actual contacts as the run goes); or, "
                       "if you have measured that this step is stable for this scene, time.policy: warn.");
    }
  } else {
    dt_ = rep.recommended;
  }
  sys_->set_time_step(dt_);
  dt_report_ = rep.text + "\ntime step used: " + fmt("%.4g", dt_) + " s (" + case_.time.mode + ", " +
               fmt("%.3f", dt_ / rep.rayleigh) + " of the Rayleigh time)";
  adaptive_.reset();
  if (case_.time.mode == "adaptive") {
    make_adaptive(std::max(dt_, rep.contact_time / 20.0));
    const dem::AdaptiveStepOptions& ao = adaptive_->options();
    dt_report_ += "\nadaptive: starts at " + fmt("%.4g", dt_) + " s, then every " + std::to_string(ao.every) +
                  " steps " + fmt("%.3g", ao.safety) +
                  " x the stability limit of the current contacts, growing by at most " + fmt("%.3g", ao.max_growth) +
                  "x per update; expected range " + fmt("%.4g", dt_) + " - " + fmt("%.4g", ao.dt_max) + " s (" +
                  fmt("%.3f", dt_ / rep.rayleigh) + " - " + fmt("%.3f", ao.dt_max / rep.rayleigh) +
                  " t_R; the upper end is the Hertz contact time at the impact speed / 20). The step counts below "
                  "are at the starting step (an upper bound).";
  }
  if (!warning.empty()) dt_report_ += "\n" + warning;  // check_time_step's text starts with "warning: "
}

void DemScene::make_adaptive(double dt_max) {
  dem::AdaptiveStepOptions ao;
  ao.every = case_.time.adapt_every;
  ao.safety = 0.7 * case_.time.safety;
  ao.max_growth = case_.time.max_growth;
  ao.dt_max = dt_max;
  adaptive_.emplace(ao);
}

std::vector<Index> DemScene::wall_group(const std::string& name) const {
  auto it = walls_by_name_.find(name);
  if (it == walls_by_name_.end()) return {};
  return it->second;
}

double DemScene::group_load(const std::string& name) const {
  double sum = 0;
  for (Index id : wall_group(name)) sum += sys_->wall(id).normal_load();
  return sum;
}

double DemScene::kinetic_energy() const { return dem::kinetic_energy(*sys_).total(); }

DemScene::Quiescence DemScene::quiescence(double grain_threshold) const {
  // Grains without any contact (e.g. flung off when a sample is cut) keep their kinetic
  // energy forever without gravity: they must not keep a packing from being static. The
  // energy of grains in contact measures the packing; the free movers are counted and
  // reported. (A loose pack being compacted is not mistaken for static: its servo walls are
  // not on target yet.)
  const std::vector<int> z = dem::coordination_numbers(*sys_, true);
  const auto& P = sys_->particles();
  Quiescence q;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const double e = 0.5 * P.mass[i] * P.v[i].squaredNorm() + 0.5 * P.inertia[i] * P.omega[i].squaredNorm();
    if (z[i] > 0) q.energy_in_contact += e;
    else if (e > grain_threshold) ++q.free_moving;
  }
  return q;
}

bool DemScene::servos_on_target(double tolerance) const {
  for (const dem::Wall& w : sys_->walls()) {
    if (w.motion != dem::WallMotion::servo) continue;
    if (ramps_.count(w.id) && sys_->time() < ramps_.at(w.id).t0 + ramps_.at(w.id).duration) return false;
    const double target = w.servo.target_force;
    const double scale = std::max(target, 1e-9);
    if (std::fabs(w.normal_load() - target) > tolerance * scale) return false;
  }
  return true;
}

void DemScene::apply_cohesion(std::optional<double> pp, std::optional<double> pw) {
  if (!pp && !pw) return;
  if (pp) materials_.set_cohesion_all(*pp);
  if (pw)
    for (std::size_t i = 0; i < materials_.num_types(); ++i)
      for (std::size_t j = 0; j < materials_.num_types(); ++j) materials_.set_wall_cohesion(i, j, *pw);
  sys_->set_materials(materials_);
}

void DemScene::apply_stage_settings(const StageSpec& s, nlohmann::json& entry) {
  for (const std::string& name : s.remove_walls) {
    for (Index id : wall_group(name)) sys_->remove_wall(id);
    walls_by_name_.erase(name);
  }
  if (s.keep_inside) {
    const std::size_t before = sys_->particles().size();
    sys_->delete_particles(s.keep_inside->build(), false);
    entry["grains_deleted"] = before - sys_->particles().size();
    if (s.keep_inside->kind == "cylinder") {
      stress_area_ = std::numbers::pi * std::pow(s.keep_inside->radius, 2);
      cut_radius_ = s.keep_inside->radius;
      cut_centre_ = s.keep_inside->centre;
      cut_axis_ = s.keep_inside->axis;
    }
  }
  apply_cohesion(s.cohesion_pp, s.cohesion_pw);
  ramps_.clear();
  for (const WallControl& c : s.walls) {
    const std::vector<Index> ids = wall_group(c.wall);
    if (ids.empty()) throw InputError("stage '" + s.name + "': wall '" + c.wall + "' was removed earlier");
    for (Index id : ids) {
      dem::Wall& w = sys_->wall(id);
      if (c.motion == "fixed") {
        w.fixed();
      } else if (c.motion == "velocity") {
        w.with_velocity(c.velocity);
      } else {
        // Default gain: full speed at zero load, proportional slow-down near the target.
        dem::ServoParams p;
        p.target_force = c.force;  // per wall: each piston of an octagon pushes with `force`
        p.max_speed = c.max_speed;
        p.gain = c.gain > 0 ? c.gain : c.max_speed / std::max(p.target_force, 1e-6);
        const double start_load = std::max(0.0, w.normal_load());
        w.with_servo(p);
        if (c.ramp_time > 0) {
          ramps_[id] = Ramp{start_load, p.target_force, sys_->time(), c.ramp_time};
          w.servo.target_force = start_load;
        }
      }
    }
  }
}

nlohmann::json DemScene::measure() const {
  nlohmann::json m;
  const dem::CoordinationStats z = dem::mean_coordination(*sys_);
  m["grains"] = sys_->particles().size();
  m["z_c"] = z.mean_all;
  m["z_c_non_rattlers"] = z.mean_non_rattlers;
  m["rattlers"] = z.rattlers;
  m["contacts"] = z.contacts;
  m["sigma_pa"] = dem::mean_stress_trace(*sys_);
  m["kinetic_energy_j"] = kinetic_energy();
  // Packing fraction in the region the grains occupy: the last cylinder cut, else the box
  // between the walls (bounding box of the grains).
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  const auto& P = sys_->particles();
  for (std::size_t i = 0; i < P.size(); ++i) {
    lo = lo.cwiseMin(P.x[i] - Vec3::Constant(P.radius[i]));
    hi = hi.cwiseMax(P.x[i] + Vec3::Constant(P.radius[i]));
  }
  if (!P.empty()) {
    // Shrink the bounding box by one mean radius so that the ragged surface layer does
    // not dilute the bulk value.
    const double rm = dem::radius_stats(P.radius).mean;
    // A pack no thicker than two radii along an axis (a monolayer) keeps its full extent
    // there: the shrunk box would be empty.
    Vec3 pad = Vec3::Constant(rm);
    for (int a = 0; a < 3; ++a)
      if (hi[a] - lo[a] <= 2 * rm) pad[a] = 0;
    // After a cylinder cut the bulk is that cylinder (a box would count its empty corners).
    const dem::Region bulk =
        cut_radius_ > rm ? dem::Region::cylinder(cut_centre_, cut_axis_, cut_radius_ - rm, lo[cut_axis_] + pad[cut_axis_],
                                                 hi[cut_axis_] - pad[cut_axis_])
                         : dem::Region::box(lo + pad, hi - pad);
    const double phi = dem::packing_fraction(*sys_, bulk);
    m["phi"] = phi;
    m["Phi_c"] = z.mean_all * phi;
  }
  nlohmann::json walls = nlohmann::json::object();
  for (const auto& [name, ids] : walls_by_name_) walls[name] = {{"load_n", group_load(name)}};
  m["walls"] = walls;
  return m;
}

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
  pr.peak_time = pr.t0;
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
    pr.entry["stress_area_m2"] = stress_area_;
  } else if (s.until.kind == "strain") {
    throw InputError("stage '" + s.name + "': 'until: strain' needs strain_wall");
  }
}

nlohmann::json DemScene::run_stage(std::size_t k, RunContext& ctx) {
  const StageSpec& s = case_.stages.at(k);
  if (s.fluid.on) return run_fluid_stage(k, ctx);
  Log& log = Log::get();
  const auto wall_start = std::chrono::steady_clock::now();
  const bool resuming = progress_.active && progress_.stage == static_cast<std::int64_t>(k);
  if (!resuming) begin_stage(k);
  StageProgress& pr = progress_;
  const Index strain_id = pr.strain_wall;
  const double h0 = pr.h0;
  const Vec3 strain_normal = strain_id >= 0 ? sys_->wall(strain_id).normal : Vec3::UnitZ();

  // Time series of the stage.
  std::vector<std::string> cols = {"time_s", "kinetic_energy_j"};
  std::vector<std::string> groups;
  for (const auto& [name, ids] : walls_by_name_) {
    groups.push_back(name);
    cols.push_back("load_" + name + "_n");
  }
  if (strain_id >= 0) cols.insert(cols.begin() + 1, {"strain", "axial_stress_pa", "top_force_n"});
  cols.push_back("dt_s");  // the step that led to the row (changes in time.mode adaptive)
  const std::string csv_name = strain_id >= 0 ? "stress_strain.csv" : ("stage_" + s.name + ".csv");
  CsvSeries csv(ctx.dir / csv_name, cols);
  for (const auto& row : pr.rows) csv.add(row);

  const double t0 = pr.t0;
  const double dt = dt_;
  const double t_end = s.until.kind == "time" ? t0 + s.until.time : t0 + s.until.max_time;
  double strain_speed = 0;
  if (strain_id >= 0) strain_speed = std::fabs(sys_->wall(strain_id).velocity.dot(strain_normal));
  const double expected_end =
      s.until.kind == "time" ? t_end
      : (s.until.kind == "strain" && strain_speed > 0) ? t0 + s.until.strain * h0 / strain_speed
                                                       : -1.0;
  const double record_dt =
      s.record_every > 0 ? s.record_every : (expected_end > 0 ? (expected_end - t0) / 200.0 : 100 * dt);
  const Index record_every = std::max<Index>(1, static_cast<Index>(std::llround(record_dt / dt)));
  const Index vtk_every = s.output_every > 0 ? std::max<Index>(1, static_cast<Index>(std::llround(s.output_every / dt))) : 0;
  const Index check_every = 50;
  const double ke_threshold = s.until.ke_per_particle * std::max<std::size_t>(1, sys_->particles().size());

  double strain = 0;
  std::string reason;
  Index& n = pr.steps;
  const Index n_start = n;
  if (!resuming) write_vtk(ctx);
  while (true) {
    // Servo ramps: target moves linearly to its final value.
    for (const auto& [id, r] : ramps_) {
      const double a = std::clamp((sys_->time() - r.t0) / r.duration, 0.0, 1.0);
      sys_->wall(id).servo.target_force = r.from + a * (r.to - r.from);
    }
    sys_->step();
    pr.dt_min = std::min(pr.dt_min, sys_->settings().dt);
    pr.dt_max = std::max(pr.dt_max, sys_->settings().dt);
    if (adaptive_) adaptive_->after_step(*sys_);  // the next step's dt, from the contacts now
    ++n;
    const double t = sys_->time();
    // Moving along its own normal (into the sample) compresses.
    if (strain_id >= 0) strain = (sys_->wall(strain_id).origin - pr.strain_origin).dot(strain_normal) / h0;
    if (n % record_every == 0) {
      std::vector<double> row = {t - t0};
      if (strain_id >= 0) {
        const double f = sys_->wall(strain_id).normal_load();
        const double stress = stress_area_ > 0 ? f / stress_area_ : 0.0;
        row.insert(row.end(), {strain, stress, f});
        if (stress > pr.peak_stress) {
          pr.peak_stress = stress, pr.strain_at_peak = strain, pr.peak_time = t;
          // The sample at the peak so far (overwritten while the stress rises).
          if (!ctx.dry) write_vtp(ctx.dir / "particles_peak.vtp", particle_polydata());
        }
      }
      row.push_back(kinetic_energy());
      for (const std::string& g : groups) row.push_back(group_load(g));
      row.push_back(sys_->settings().dt);
      csv.add(row);
      pr.rows.push_back(row);
      if (csv.rows() % 50 == 0) csv.flush();
    }
    if (vtk_every > 0 && n % vtk_every == 0) write_vtk(ctx);
    if (n % check_every == 0) {
      log.progress(s.name, t - t0, expected_end > 0 ? expected_end - t0 : -1, n);
      const bool may_stop = s.until.kind == "static" && t - t0 >= s.until.min_time;
      const Quiescence q = may_stop ? quiescence(s.until.ke_per_particle) : Quiescence{};
      if (may_stop && q.energy_in_contact < ke_threshold && servos_on_target(s.until.force_tolerance)) {
        pr.entry["free_moving_grains_at_end"] = q.free_moving;
        reason = "static";
        break;
      }
    }
    if (s.until.kind == "strain" && strain >= s.until.strain) {
      reason = "strain reached";
      break;
    }
    if (t >= t_end - 0.5 * sys_->settings().dt) {
      if (s.until.kind == "time") {
        reason = "time reached";
        break;
      }
      csv.flush();
      throw InputError("stage '" + s.name + "' did not reach its end condition (" + s.until.kind + ") within max_time = " +
                       fmt("%g", s.until.max_time) + " s of simulated time; raise max_time or loosen the criterion" +
                       (s.until.kind == "static" ? " (kinetic_energy_per_grain, force_tolerance)" : ""));
    }
    // Polled once the step is complete (its row recorded, its end tests done): the
    // checkpoint then continues with the next step exactly as the uninterrupted run.
    if (interrupt_after_step(s.name, n)) {
      csv.flush();
      throw Interrupted{};
    }
  }
  // The stage ended on this step: a signal (or the test trigger) now stops the run before
  // the next stage (runner), the stage being complete.
  interrupt_after_step(s.name, n);
  log.end_progress();
  csv.flush();
  write_vtk(ctx);

  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::json entry = pr.entry;  // copied after the loop: holds what the loop added
  entry["end_reason"] = reason;
  entry["steps"] = n;
  entry["simulated_time_s"] = sys_->time() - t0;
  entry["wall_time_s"] = wall_s;
  entry["steps_per_s"] = wall_s > 0 ? (n - n_start) / wall_s : 0.0;
  entry["dt_min_s"] = pr.dt_max > 0 ? pr.dt_min : sys_->settings().dt;
  entry["dt_max_s"] = pr.dt_max > 0 ? pr.dt_max : sys_->settings().dt;
  entry["measurements"] = measure();
  if (strain_id >= 0) {
    entry["final_strain"] = strain;
    entry["ucs_pa"] = std::max(0.0, pr.peak_stress);
    entry["strain_at_peak"] = pr.strain_at_peak;
    entry["peak_time_s"] = pr.peak_time - t0;
  }
  entry["grains_lost_total"] = sys_->lost_particles().size();
  log.info("stage " + s.name + ": " + reason + " after " + std::to_string(n) + " steps (" +
           fmt("%.4g", sys_->time() - t0) + " s simulated, " + fmt("%.1f", wall_s) + " s wall), " +
           std::to_string(sys_->particles().size()) + " grains");
  progress_ = StageProgress{};
  return entry;
}

PolyData DemScene::particle_polydata() const {
  const dem::ParticleFields f = dem::particle_fields(*sys_, true);
  PolyData p;
  const std::size_t n = f.id.size();
  p.points.reserve(3 * n);
  DataArray radius{"radius", 1, {}}, vel{"velocity", 3, {}}, omg{"angular_velocity", 3, {}}, force{"force", 3, {}},
      stress{"stress", 9, {}};
  IntArray id{"id", {}}, type{"type", {}}, coord{"coordination", {}};
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      p.points.push_back(f.position[i][a]);
      vel.values.push_back(f.velocity[i][a]);
      omg.values.push_back(f.omega[i][a]);
      force.values.push_back(f.force[i][a]);
    }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) stress.values.push_back(f.stress[i](a, b));
    radius.values.push_back(f.radius[i]);
    id.values.push_back(f.id[i]);
    type.values.push_back(f.type[i]);
    coord.values.push_back(f.coordination[i]);
  }
  p.point_data = {radius, vel, omg, force, stress};
  p.point_ints = {id, type, coord};
  return p;
}

void DemScene::write_vtk(RunContext& ctx) {
  if (ctx.dry) return;
  const PolyData p = particle_polydata();
  const std::string file = "particles_" + std::to_string(vtk_count_) + ".vtp";
  write_vtp(ctx.dir / file, p);
  ctx.pvd("particles").add(sys_->time(), file);

  const dem::WallMesh m = dem::wall_mesh(*sys_);
  if (!m.triangles.empty()) {
    PolyData w;
    for (const Vec3& v : m.vertices) w.points.insert(w.points.end(), {v.x(), v.y(), v.z()});
    for (const auto& t : m.triangles) w.triangles.push_back({t[0], t[1], t[2]});
    const std::string wf = "walls_" + std::to_string(vtk_count_) + ".vtp";
    write_vtp(ctx.dir / wf, w);
    ctx.pvd("walls").add(sys_->time(), wf);
  }
  ++vtk_count_;
}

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
  // Cost model: ns per grain-step on one thread, from `softsand bench dem` on this machine
  // kind (7e6 grain-steps/s on one core for a dense cohesive pack), and 1.8x on 2 threads.
  const double ns_per_grain_step = 150.0;
  const int th = threads > 0 ? threads : 2;
  const double speedup = th == 1 ? 1.0 : 0.9 * th;
  const double grains = static_cast<double>(P.size());
  double total_steps = 0, seconds = 0, grains_after_cut = grains;
  os << "stages:\n";
  for (const StageSpec& s : case_.stages) {
    double steps = 0;
    std::string how;
    if (s.until.kind == "time") {
      steps = s.until.time / dt_;
      how = "time " + fmt("%g", s.until.time) + " s";
    } else if (s.until.kind == "strain") {
      double v = 0;
      for (const WallControl& c : s.walls)
        if (c.wall == s.strain_wall && c.motion == "velocity") v = c.velocity.norm();
      double h = 0;
      for (const WallSpec& a : case_.walls)
        for (const WallSpec& b : case_.walls)
          if (a.kind == "plane" && b.kind == "plane" && a.normal.normalized().dot(b.normal.normalized()) < -0.999)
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
    if (s.keep_inside && s.keep_inside->kind == "cylinder" && case_.particles.insert) {
      const dem::Region all = case_.particles.insert->region.build();
      const dem::Region kept = s.keep_inside->build();
      stage_grains = grains * std::min(1.0, kept.volume() / all.volume() * 2.2);  // ~2.2x compaction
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

void DemScene::save(Checkpoint& ck) const {
  dem::put_dem_state(ck, "dem/", sys_->state());
  // Scene bookkeeping: which walls still exist (by name), their motion laws, cohesion.
  std::vector<std::int64_t> motion, alive;
  std::vector<double> servo;
  for (const dem::Wall& w : sys_->walls()) {
    motion.push_back(static_cast<std::int64_t>(w.motion));
    servo.insert(servo.end(), {w.servo.target_force, w.servo.max_speed, w.servo.gain});
  }
  ck.put("scene/wall_motion", motion);
  ck.put("scene/wall_servo", servo);
  std::string names;
  for (const auto& [name, ids] : walls_by_name_) {
    names += name + "\n";
    ck.put("scene/walls_by_name/" + name, std::vector<std::int64_t>(ids.begin(), ids.end()));
  }
  ck.put_text("scene/wall_names", names);
  std::vector<double> coh;
  for (std::size_t i = 0; i < materials_.num_types(); ++i)
    for (std::size_t j = 0; j < materials_.num_types(); ++j)
      coh.insert(coh.end(), {materials_.pp(i, j).cohesion, materials_.pw(i, j).cohesion});
  ck.put("scene/cohesion", coh);
  ck.put_scalar("scene/dt", dt_);
  ck.put_scalar("scene/dt_current", sys_->settings().dt);  // differs from dt in adaptive mode
  if (adaptive_) ck.put_scalar("scene/dt_adaptive_max", adaptive_->options().dt_max);
  ck.put_scalar("scene/stress_area", stress_area_);
  ck.put("scene/cut", std::vector<double>{cut_radius_, cut_centre_.x(), cut_centre_.y(), cut_centre_.z(),
                                          static_cast<double>(cut_axis_)});
  ck.put_scalar_int("scene/vtk_count", vtk_count_);
  ck.put_scalar_int("scene/fluid_vtk_count", fluid_vtk_count_);
  ck.put_scalar_int("fluid/active", fluid_ ? 1 : 0);
  if (fluid_) fluid_->save(ck);  // populations, solid fractions, hydrodynamic forces, pressures
  // A stage in progress (checkpoint on SIGINT).
  const StageProgress& pr = progress_;
  ck.put_scalar_int("stage/active", pr.active ? 1 : 0);
  if (pr.active) {
    ck.put_scalar_int("stage/index", pr.stage);
    ck.put_scalar_int("stage/steps", pr.steps);
    ck.put_scalar_int("stage/strain_wall", pr.strain_wall);
    ck.put("stage/values", std::vector<double>{pr.t0, pr.h0, pr.strain_origin.x(), pr.strain_origin.y(),
                                              pr.strain_origin.z(), pr.peak_stress, pr.strain_at_peak, pr.peak_time});
    std::vector<double> rows;
    for (const auto& r : pr.rows) rows.insert(rows.end(), r.begin(), r.end());
    ck.put("stage/rows", rows);
    ck.put_scalar_int("stage/row_width", pr.rows.empty() ? 0 : static_cast<std::int64_t>(pr.rows[0].size()));
    ck.put_text("stage/entry", pr.entry.dump());
    ck.put("stage/dt_range", std::vector<double>{pr.dt_min, pr.dt_max});
    std::vector<std::int64_t> ramp_ids;
    std::vector<double> ramp_values;
    for (const auto& [id, r] : ramps_) {
      ramp_ids.push_back(id);
      ramp_values.insert(ramp_values.end(), {r.from, r.to, r.t0, r.duration});
    }
    ck.put("stage/ramp_ids", ramp_ids);
    ck.put("stage/ramp_values", ramp_values);
  }
}

void DemScene::load(const Checkpoint& ck) {
  create_system();  // walls and settings from the case; particles come from the checkpoint
  auto ints = [&](const std::string& k) { return ck.ints(k); };  // copies, small
  // Walls: keep those the checkpoint has, in its order.
  std::map<std::string, std::vector<Index>> by_name;
  std::istringstream names(ck.text("scene/wall_names"));
  for (std::string name; std::getline(names, name);) {
    const auto ids = ints("scene/walls_by_name/" + name);
    by_name[name] = std::vector<Index>(ids.begin(), ids.end());
  }
  std::vector<Index> keep;
  for (const auto& [name, ids] : by_name) keep.insert(keep.end(), ids.begin(), ids.end());
  std::vector<Index> all;
  for (const dem::Wall& w : sys_->walls()) all.push_back(w.id);
  for (Index id : all)
    if (std::find(keep.begin(), keep.end(), id) == keep.end()) sys_->remove_wall(id);
  walls_by_name_ = by_name;
  const auto motion = ints("scene/wall_motion");
  const auto& servo = ck.reals("scene/wall_servo");
  if (motion.size() != sys_->walls().size()) throw InputError("checkpoint does not match the case's walls");
  for (std::size_t k = 0; k < sys_->walls().size(); ++k) {
    dem::Wall& w = sys_->wall(sys_->walls()[k].id);
    w.motion = static_cast<dem::WallMotion>(motion[k]);
    w.servo = dem::ServoParams{servo[3 * k], servo[3 * k + 1], servo[3 * k + 2]};
  }
  const auto& coh = ck.reals("scene/cohesion");
  const std::size_t nt = materials_.num_types();
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t j = 0; j < nt; ++j) {
      materials_.set_cohesion(i, j, coh[2 * (i * nt + j)]);
      materials_.set_wall_cohesion(i, j, coh[2 * (i * nt + j) + 1]);
    }
  sys_->set_materials(materials_);
  dt_ = ck.scalar("scene/dt");
  sys_->set_time_step(ck.has("scene/dt_current") ? ck.scalar("scene/dt_current") : dt_);
  adaptive_.reset();
  if (case_.time.mode == "adaptive") {
    if (!ck.has("scene/dt_adaptive_max"))
      throw InputError("the checkpoint was not written in time.mode adaptive; restart it with the mode it ran in");
    make_adaptive(ck.scalar("scene/dt_adaptive_max"));
  }
  stress_area_ = ck.scalar("scene/stress_area");
  const auto& cut = ck.reals("scene/cut");
  cut_radius_ = cut.at(0);
  cut_centre_ = Vec3(cut.at(1), cut.at(2), cut.at(3));
  cut_axis_ = static_cast<int>(cut.at(4));
  vtk_count_ = static_cast<int>(ck.scalar_int("scene/vtk_count"));

  sys_->set_state(dem::get_dem_state(ck, "dem/"));
  fluid_.reset();
  fluid_vtk_count_ = static_cast<int>(ck.scalar_int("scene/fluid_vtk_count"));
  if (ck.scalar_int("fluid/active") == 1) {
    if (!case_.fluid) throw InputError("the checkpoint has a fluid but the case has no fluid section");
    ensure_fluid();  // the same lattice and boundaries (walls are where they were saved)
    fluid_->restore(ck);
  }

  progress_ = StageProgress{};
  ramps_.clear();
  if (ck.scalar_int("stage/active") == 1) {
    StageProgress& pr = progress_;
    pr.active = true;
    pr.stage = ck.scalar_int("stage/index");
    pr.steps = ck.scalar_int("stage/steps");
    pr.strain_wall = ck.scalar_int("stage/strain_wall");
    const auto& v = ck.reals("stage/values");
    pr.t0 = v.at(0);
    pr.h0 = v.at(1);
    pr.strain_origin = Vec3(v.at(2), v.at(3), v.at(4));
    pr.peak_stress = v.at(5);
    pr.strain_at_peak = v.at(6);
    pr.peak_time = v.at(7);
    const auto& rows = ck.reals("stage/rows");
    const auto width = static_cast<std::size_t>(ck.scalar_int("stage/row_width"));
    for (std::size_t i = 0; width > 0 && i + width <= rows.size(); i += width)
      pr.rows.emplace_back(rows.begin() + static_cast<std::ptrdiff_t>(i), rows.begin() + static_cast<std::ptrdiff_t>(i + width));
    pr.entry = nlohmann::json::parse(ck.text("stage/entry"));
    if (ck.has("stage/dt_range")) {
      const auto& r = ck.reals("stage/dt_range");
      pr.dt_min = r.at(0);
      pr.dt_max = r.at(1);
    }
    const auto ids = ck.ints("stage/ramp_ids");
    const auto& rv = ck.reals("stage/ramp_values");
    for (std::size_t i = 0; i < ids.size(); ++i)
      ramps_[ids[i]] = Ramp{rv[4 * i], rv[4 * i + 1], rv[4 * i + 2], rv[4 * i + 3]};
  }
}

}  // namespace softsand::app
