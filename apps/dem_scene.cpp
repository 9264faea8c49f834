#include "apps/dem_scene.hpp"

#include "apps/fluid_stage.hpp"

#include "apps/text_format.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "dem/fields.hpp"
#include "dem/insertion.hpp"
#include "dem/measure.hpp"
#include "dem/particle_io.hpp"
#include "dem/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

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
    std::vector<dem::Wall> made = w.shape->make(w);
    for (std::size_t k = 0; k < made.size(); ++k) {
      dem::Wall& m = made[k];
      m.name = made.size() > 1 ? w.name + std::to_string(k) : w.name;
      m.material_type = w.material_type;
      m.fluid_transparent = w.fluid_transparent;
      walls_by_name_[w.name].push_back(sys_->add_wall(m));
    }
  }
}

double DemScene::servo_stress(const StageSpec& st) const {
  double p = 0;
  for (const WallControl& c : st.walls) {
    if (c.motion != dem::WallMotion::servo) continue;
    for (const WallSpec& w : case_.walls) {
      if (w.name != c.wall) continue;
      const double area = w.shape->servo_face_area(w);
      if (area > 0) p = std::max(p, c.force / area);
    }
  }
  return p;
}

double DemScene::mean_grain_radius() const {
  if (case_.particles.insert) return 0.5 * case_.particles.insert->diameter.mean;
  if (sys_) return dem::radius_stats(sys_->particles().radius).mean;
  return 0;
}

double DemScene::equilibrium_overlap(double ch, double p, double r) const {
  double overlap = 0;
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
        // The Ch suggested keeps a 10% margin below the estimate of the largest admissible one.
        constexpr double kSuggestedCohesionMargin = 0.9;
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "cohesion Ch = %g Pa with a confining stress of %g Pa is too strong for Young's modulus %g "
                      "Pa: Hertz repulsion cannot balance it at any overlap below the grain radius (grains would "
                      "fuse and blow apart); keep Ch below about %g Pa (or raise Y)",
                      ch, p, m.young, y_eff * 2 / (3 * std::numbers::pi) * std::sqrt(0.5) * kSuggestedCohesionMargin);
        throw InputError(buf);
      }
      for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) < 0 ? lo : hi) = mid;
      }
      overlap = std::max(overlap, hi);
    }
    return overlap;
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
    overlap = std::max(overlap, *d);
  }
  return overlap;
}

double DemScene::expected_overlap_ratio() const {
  // The contact stiffness grows with the overlap (Hertz: with its square root), so the stable
  // time step falls as the overlaps deepen. Two things deepen them: cohesion pulls a contact
  // to the overlap where the normal force equals Ch A (Hertz: delta / R* ~ (3 pi Ch / (2 Y*))^2
  // = 0.076 for the paper's Y = 1e7 Pa and Ch = 3e5 Pa), and the confining stress p of servo
  // walls adds a force of about p d^2 per contact. A step sized for 1% overlaps blew up at
  // both (seen: ucs_small at Ch = 3e5 Pa, and the miniature sample at 30-65 kPa). The
  // estimate is the law's equilibrium overlap under p d^2 and the largest cohesion of any
  // stage for two mean grains, with a margin of 1.5.
  if (case_.time.expected_overlap > 0) return case_.time.expected_overlap;
  double ch = 0, p = 0;
  for (const StageSpec& st : case_.stages) {
    if (st.cohesion_pp) ch = std::max(ch, *st.cohesion_pp);
    p = std::max(p, servo_stress(st));
  }
  const double r = mean_grain_radius();
  if (r <= 0) return 0.01;
  return std::min(std::max(0.01, 1.5 * equilibrium_overlap(ch, p, r) / r), 0.3);
}

double DemScene::expected_adaptive_step(const StageSpec& st, double ch) const {
  // The adaptive step follows the contacts as they are: a stage's typical contact is at the
  // equilibrium of its own cohesion and servo stress (no margin: the step is re-taken from the
  // actual contacts as they deepen), for which the same damped multi-contact limit as the
  // automatic step's holds. Measured on ucs_small (seeds 1-3, docs/ucs/results.md): the run's
  // total within 10% (571k expected, 519-581k run); a single static stage by up to 40% either
  // way, as its settling time varies between seeds.
  if (!adaptive_) return dt_;
  const double r = mean_grain_radius();
  if (r <= 0) return dt_;
  dem::TimeStepOptions opt = step_options_;
  opt.overlap_ratio = std::max(0.01, equilibrium_overlap(ch, servo_stress(st), r) / r);
  const double dt = dem::recommend_time_step(materials_, step_radii_.first, step_radii_.second, opt).recommended;
  return std::clamp(dt, dt_, adaptive_->options().dt_max);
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
  opt.contact = case_.contact;
  step_options_ = opt;
  step_radii_ = {r_min, r_mean};
  opt.overlap_ratio = expected_overlap_ratio();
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
                  "are at each stage's expected step: " + fmt("%.3g", ao.safety) + " x the limit at the overlap of "
                  "its cohesion and servo stress, within that range.";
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

double DemScene::group_position(const std::string& name) const {
  const std::vector<Index> ids = wall_group(name);
  if (ids.empty()) return 0.0;
  const dem::Wall& first = sys_->wall(ids[0]);
  if (first.shape == dem::WallShape::cylinder) return first.radius;
  if (ids.size() == 1) {
    int a = 0;
    first.normal.cwiseAbs().maxCoeff(&a);
    return first.origin[a];
  }
  Vec3 c = Vec3::Zero();
  for (Index id : ids) c += sys_->wall(id).origin;
  c /= static_cast<double>(ids.size());
  double sum = 0;
  for (Index id : ids) sum += std::fabs((sys_->wall(id).origin - c).dot(sys_->wall(id).normal));
  return sum / static_cast<double>(ids.size());
}

double DemScene::sample_radius(const Vec3& axis) const {
  const auto& P = sys_->particles();
  if (P.empty()) return 0.0;
  const Vec3 n = axis.normalized();
  Vec3 c = Vec3::Zero();
  double r_mean = 0;
  for (std::size_t i = 0; i < P.size(); ++i) c += P.x[i], r_mean += P.radius[i];
  c /= static_cast<double>(P.size());
  r_mean /= static_cast<double>(P.size());
  double rho2 = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec3 d = P.x[i] - c;
    rho2 += (d - d.dot(n) * n).squaredNorm();
  }
  return std::sqrt(2 * rho2 / static_cast<double>(P.size())) + r_mean;
}

std::vector<double> DemScene::loading_damage() const {
  return loading_bonds_.size() > 0 ? dem::bond_damage(*sys_, loading_bonds_).damage_per_grain()
                                   : std::vector<double>(sys_->particles().size(), 0.0);
}

std::vector<double> DemScene::damage_section(const Vec3& axis, const std::vector<double>& d) const {
  const auto& P = sys_->particles();
  std::vector<double> out;
  if (P.empty()) return out;
  const Vec3 up = -axis.normalized();
  int least = 0;
  up.cwiseAbs().minCoeff(&least);
  const Vec3 across = (Vec3::Unit(least) - Vec3::Unit(least).dot(up) * up).normalized();
  const Vec3 depth = up.cross(across);
  Vec3 c = Vec3::Zero();
  double r_mean = 0;
  for (std::size_t i = 0; i < P.size(); ++i) c += P.x[i], r_mean += P.radius[i];
  c /= static_cast<double>(P.size());
  r_mean /= static_cast<double>(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec3 r = P.x[i] - c;
    if (std::fabs(r.dot(depth)) > 2 * r_mean) continue;
    out.insert(out.end(), {r.dot(across), P.x[i].dot(up), P.radius[i], d[i]});
  }
  return out;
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
    const auto ramp = progress_.ramps.find(w.id);
    if (ramp != progress_.ramps.end() && sys_->time() < ramp->second.t0 + ramp->second.duration) return false;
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
    if (s.keep_inside->kind == RegionSpec::Kind::cylinder) {
      stress_area_ = std::numbers::pi * std::pow(s.keep_inside->radius, 2);
      cut_radius_ = s.keep_inside->radius;
      cut_centre_ = s.keep_inside->centre;
      cut_axis_ = s.keep_inside->axis;
    }
  }
  apply_cohesion(s.cohesion_pp, s.cohesion_pw);
  progress_.ramps.clear();
  for (const WallControl& c : s.walls) {
    const std::vector<Index> ids = wall_group(c.wall);
    if (ids.empty()) throw InputError("stage '" + s.name + "': wall '" + c.wall + "' was removed earlier");
    for (Index id : ids) {
      dem::Wall& w = sys_->wall(id);
      if (c.motion == dem::WallMotion::fixed) {
        w.fixed();
      } else if (c.motion == dem::WallMotion::velocity) {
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
          progress_.ramps[id] = ServoRamp{start_load, p.target_force, sys_->time(), c.ramp_time};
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
  // Packing fraction in the region the grains occupy: the last cylinder cut, else the
  // octagon of pistons, else the box between the walls (bounding box of the grains).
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
    // After a cylinder cut the bulk is that cylinder; before it, the octagon of pistons that
    // holds the grains, where there is one (a box would count the empty corners of either).
    const WallSpec* octagon = nullptr;
    for (const WallSpec& w : case_.walls)
      if (w.shape && w.shape->name == "octagon" && walls_by_name_.count(w.name)) octagon = &w;
    const dem::Region bulk = [&] {
      if (cut_radius_ > rm)
        return dem::Region::cylinder(cut_centre_, cut_axis_, cut_radius_ - rm, lo[cut_axis_] + pad[cut_axis_],
                                     hi[cut_axis_] - pad[cut_axis_]);
      if (octagon && group_position(octagon->name) > 2 * rm) {
        const int a = octagon->axis;
        return dem::Region::octagonal_prism(octagon->point, a, group_position(octagon->name) - rm, lo[a] + pad[a],
                                            hi[a] - pad[a]);
      }
      return dem::Region::box(lo + pad, hi - pad);
    }();
    const double phi = dem::packing_fraction(*sys_, bulk);
    m["phi"] = phi;
    m["Phi_c"] = z.mean_all * phi;
  }
  nlohmann::json walls = nlohmann::json::object();
  for (const auto& [name, ids] : walls_by_name_) walls[name] = {{"load_n", group_load(name)}};
  m["walls"] = walls;
  return m;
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
  if (bonds_.size() > 0) {
    // The damage of the cement: per grain its bonds (contacts at the end of cementation) and
    // the fraction of them broken now (dem/bonds.hpp).
    const dem::BondDamage d = dem::bond_damage(*sys_, bonds_);
    p.point_data.push_back(DataArray{"bond_damage", 1, d.damage_per_grain()});
    p.point_ints.push_back(IntArray{"bonds", {d.bonds_per_grain.begin(), d.bonds_per_grain.end()}});
  }
  if (loading_bonds_.size() > 0)  // of the bonds intact when the loading began, the broken fraction
    p.point_data.push_back(DataArray{"loading_damage", 1, loading_damage()});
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

}  // namespace softsand::app
