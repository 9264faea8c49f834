// DemScene's fluid stages: the resolved LBM-DEM coupling run on the scene's grains, with
// the fluid's time series, slice images and the paper's measurements (inflow, fracture).
#include "apps/dem_scene.hpp"
#include "apps/cost_model.hpp"
#include "apps/fluid_stage.hpp"
#include "apps/peak_memory.hpp"

#include "apps/text_format.hpp"
#include "coupling/fracture_pattern.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/table.hpp"
#include "dem/measure.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace softsand::app {

namespace {

using StageClock = std::chrono::steady_clock;
double seconds_since(StageClock::time_point t0) {
  return std::chrono::duration<double>(StageClock::now() - t0).count();
}

// Wall time of the parts of a fluid stage around its coupled steps (s); with the step's own
// parts (coupling::StepTimes) they account for the stage's wall time, the rest is "other".
struct StageParts {
  double setup = 0;         // the fluid system (lattice, boundaries, first map), the stage's files
  double records = 0;       // the rows of the fluid CSV: fluid mass, inflow, storage, energy
  double fracture = 0;      // the fracture measures of each row (slice coverage, clusters, pattern)
  double watchdog = 0;      // the LBM watchdog scans
  double output = 0;        // VTK of grains, walls and the fluid slice
  double end_measures = 0;  // the stage's summary: speeds, measurements, fracture pattern and images
};



struct Diameters {
  double min = 0, mean = 0;
};
Diameters diameters(const dem::DemSystem& sys, const DemCase& c) {
  Diameters d;
  if (!sys.particles().empty()) {
    const dem::RadiusStats r = dem::radius_stats(sys.particles().radius);
    d.min = 2 * r.min;
    d.mean = 2 * r.mean;
  } else if (c.particles.insert) {
    d.min = c.particles.insert->diameter.min;
    d.mean = c.particles.insert->diameter.mean;
  }
  return d;
}

// Where the fracture pattern is measured from, on the slice grid: the axis of the inlet (the
// boundary of the stage's first pressure control, when it is a cylinder along z; otherwise
// the grid's centre), its radius, the distance from the axis to the nearest side of the grid
// (the cell radius), and spurs shorter than a mean grain radius.
coupling::PatternFrame pattern_frame(const FluidSpec& fluid, const FluidStageSpec& stage,
                                     const coupling::FractureGrid& g, double mean_diameter) {
  const double hx = (g.hi.x() - g.lo.x()) / g.n[0], hy = (g.hi.y() - g.lo.y()) / g.n[1];
  double cx = 0.5 * (g.lo.x() + g.hi.x()), cy = 0.5 * (g.lo.y() + g.hi.y()), r_inlet = 0;
  if (!stage.pressures.empty())
    for (const FluidBoundarySpec& b : fluid.boundaries)
      if (b.name == stage.pressures.front().boundary && b.inside && b.inside->kind == RegionSpec::Kind::cylinder && b.inside->axis == 2) {
        cx = b.inside->centre.x();
        cy = b.inside->centre.y();
        r_inlet = b.inside->radius;
      }
  coupling::PatternFrame f;
  f.centre_i = (cx - g.lo.x()) / hx - 0.5;  // cell i has its centre at lo + (i + 1/2) h
  f.centre_j = (cy - g.lo.y()) / hy - 0.5;
  f.inlet_radius = r_inlet / hx;
  f.cell_radius = std::max(1.0, std::min({cx - g.lo.x(), g.hi.x() - cx, cy - g.lo.y(), g.hi.y() - cy}) / hx);
  f.min_branch_cells = std::max(1, static_cast<int>(std::lround(0.5 * mean_diameter / hx)));
  return f;
}

}  // namespace

std::vector<double> DemScene::stage_pressures() const {
  std::vector<double> p;
  for (const StageSpec& s : case_.stages)
    for (const PressureControl& c : s.fluid.pressures) p.push_back(c.pressure);
  return p;
}

void DemScene::ensure_fluid() {
  if (fluid_) return;
  const FluidSpec& spec = *case_.fluid;
  const Diameters d = diameters(*sys_, case_);
  const FluidPlan plan = plan_fluid(spec, dt_, d.min, d.mean, sys_->particles().size(), stage_pressures());
  Log::get().info(plan.text);
  auto lookup = [this](const std::string& name) {
    std::vector<const dem::Wall*> out;
    for (Index id : wall_group(name)) out.push_back(&sys_->wall(id));
    return out;
  };
  fluid_ = std::make_unique<FluidStage>(spec, plan, *sys_, lookup);
}

std::string DemScene::fluid_check_report(int threads) const {
  if (!case_.fluid) return {};
  const FluidSpec& spec = *case_.fluid;
  const Diameters d = diameters(*sys_, case_);
  const FluidPlan plan = plan_fluid(spec, dt_, d.min, d.mean, sys_->particles().size(), stage_pressures());
  std::ostringstream os;
  os << plan.text;
  // Cost model of a coupled step (apps/cost_model.hpp): the lattice cells, plus the DEM
  // sub-steps of the grains.
  const int th = threads > 0 ? threads : 2;
  const double efficiency = cost_model::kParallelEfficiency;
  const double cells = double(spec.cells[0]) * spec.cells[1] * spec.cells[2];
  const double lbm_s = cells / (cost_model::kLbmCellsPerSecond * efficiency * th);
  const double dem_s = double(sys_->particles().size()) * plan.subcycling.substeps *
                       (cost_model::kDemNsPerGrainStep * 1e-9) / (efficiency * th);
  double steps = 0;
  for (const StageSpec& s : case_.stages)
    if (s.fluid.on) steps += s.until.time / plan.units.dt();
  os << "fluid stages: " << fmt("%.4g", steps) << " coupled steps of " << fmt("%.3g", plan.units.dt()) << " s, about "
     << fmt("%.3g", (lbm_s + dem_s) * 1e3) << " ms each on " << th << " thread(s): " << fmt("%.3g", steps * (lbm_s + dem_s))
     << " s (" << fmt("%.2g", steps * (lbm_s + dem_s) / 3600) << " h)\n";
  return os.str();
}

void DemScene::write_fluid_vtk(RunContext& ctx) {
  if (ctx.dry || !fluid_) return;
  const FluidSpec& spec = fluid_->spec();
  // The lattice layer at the height of the fracture slice (the two grids may differ).
  int k = spec.cells[2] / 2;
  if (spec.fracture) {
    const coupling::FractureGrid& g = spec.fracture->grid;
    const double z = g.lo.z() + (g.slice + 0.5) * (g.hi.z() - g.lo.z()) / g.n[2];
    k = std::clamp(int(std::floor((z - spec.lo.z()) / spec.dx)), 0, spec.cells[2] - 1);
  }
  const FluidStage::Slice sl = fluid_->slice(k);
  ImageData img;
  img.cells = {spec.cells[0], spec.cells[1], 1};
  img.origin = {spec.lo.x(), spec.lo.y(), spec.lo.z() + k * spec.dx};
  img.spacing = {spec.dx, spec.dx, spec.dx};
  DataArray p{"pressure", 1, sl.pressure}, e{"solid_fraction", 1, sl.solid}, v{"velocity", 3, {}};
  v.values.reserve(3 * sl.velocity.size());
  for (const auto& u : sl.velocity) v.values.insert(v.values.end(), u.begin(), u.end());
  img.cell_data = {p, v, e};
  const std::string file = "fluid_slice_" + std::to_string(fluid_vtk_count_) + ".vti";
  write_vti(ctx.dir / file, img);
  ctx.pvd("fluid_slice").add(sys_->time(), file);
  ++fluid_vtk_count_;
}

namespace {

// One coupled LBM-DEM step (with its DEM sub-steps), the inlet pressure ramps before it,
// and the fluid's watchdog and the progress line every check_every steps.
class CoupledStepper : public Stepper {
 public:
  CoupledStepper(FluidStage& fl, const dem::DemSystem& dem, std::string stage, double t0, double span,
                 double& watchdog_s)
      : fl_(fl), dem_(dem), stage_(std::move(stage)), t0_(t0), span_(span), watchdog_s_(watchdog_s),
        check_every_(std::max<Index>(1, static_cast<Index>(fl.spec().check_every))) {}
  void before_step() override { fl_.apply_ramps(dem_.time()); }
  void step() override { fl_.system().step(); }
  double time() const override { return dem_.time(); }
  double step_size() const override { return fl_.system().units().dt(); }
  void after_step(Index n) override {
    if (n % check_every_ != 0) return;
    const auto t = StageClock::now();
    fl_.system().check_fluid();
    watchdog_s_ += seconds_since(t);
    Log::get().progress(stage_, dem_.time() - t0_, span_, n);
  }
  void finish() override {
    const auto t = StageClock::now();
    fl_.system().check_fluid();
    watchdog_s_ += seconds_since(t);
  }

 private:
  FluidStage& fl_;
  const dem::DemSystem& dem_;
  std::string stage_;
  double t0_, span_;
  double& watchdog_s_;
  Index check_every_;
};

// The shape of the region the injection opened in `after` (coupling/fracture_pattern.hpp).
coupling::FracturePattern opened_pattern(const FluidStage& fl, const FluidStageSpec& stage, const dem::DemSystem& dem,
                                         const DemCase& c, const coupling::FractureSlice& after) {
  const coupling::PatternFrame frame = pattern_frame(fl.spec(), stage, fl.spec().fracture->grid, diameters(dem, c).mean);
  return coupling::measure_pattern(
      coupling::opened_region(fl.fracture_baseline(), after, static_cast<int>(std::lround(frame.centre_i)),
                              static_cast<int>(std::lround(frame.centre_j)), fl.spec().fracture->grid.min_cluster),
      after.nx, after.ny, frame);
}

// The grains whose centre has moved more than their diameter since the stage began (the
// paper's "dislocation" of weak packs, against the opening of cemented ones).
Index displaced_grains(const dem::DemSystem& dem, const StageProgress& pr) {
  std::unordered_map<std::int64_t, std::size_t> start;
  for (std::size_t k = 0; k < pr.start_ids.size(); ++k) start.emplace(pr.start_ids[k], k);
  const dem::ParticleStore& p = dem.particles();
  std::vector<Vec3> x0, x;
  std::vector<double> d;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto it = start.find(p.id[i]);
    if (it == start.end()) continue;
    const std::size_t k = it->second;
    x0.emplace_back(pr.start_x[3 * k], pr.start_x[3 * k + 1], pr.start_x[3 * k + 2]);
    x.push_back(p.x[i]);
    d.push_back(2 * p.radius[i]);
  }
  return coupling::grains_displaced(x0, x, d);
}

// The paper's fracture measures at the end of the stage: the area opened against the
// baseline, its clusters and the shape of the opened region (coupling/fracture_pattern.hpp),
// the slice as PNG and VTK image.
class FractureRecorder : public Recorder {
 public:
  FractureRecorder(const FluidStage& fl, const FluidStageSpec& stage, const dem::DemSystem& dem, const DemCase& c,
                   const RunContext& ctx, std::string name, double& seconds)
      : fl_(fl), stage_(stage), dem_(dem), case_(c), ctx_(ctx), name_(std::move(name)), seconds_(seconds) {}
  void after_step(const StepInfo&) override {}
  void finish() override {
    const auto t_start = StageClock::now();
    measure();
    seconds_ += seconds_since(t_start);
  }
  void summarize(nlohmann::json& entry) const override { entry.update(figures_); }

 private:
  void measure() {
    const FluidStage& fl = fl_;
    const coupling::FractureSlice after = fl.fracture_slice();
    const coupling::FractureArea a = coupling::fracture_area(fl.fracture_baseline(), after);
    nlohmann::json& entry = figures_;
    entry["fracture_area_cells"] = a.cells;
    entry["fracture_area_m2"] = a.m2;
    entry["fracture_new_open_cells"] = a.new_open_cells;
    entry["open_clusters_before"] = a.clusters_before;
    entry["open_clusters_after"] = a.clusters_after;
    entry["largest_open_cluster_cells"] = a.largest_after;
    const coupling::FracturePattern pat = opened_pattern(fl, stage_, dem_, case_, after);
    entry["fracture_branches"] = pat.branches;
    entry["fracture_tips"] = pat.tips;
    entry["fracture_junctions"] = pat.junctions;
    entry["fracture_radial_reach"] = pat.radial_reach;
    entry["fracture_angular_coverage"] = pat.angular_coverage;
    entry["fracture_dimension"] = pat.dimension;
    if (!ctx_.dry) {
      const std::string png = "fracture_" + name_ + ".png";
      coupling::write_fracture_png(ctx_.dir / png, after, &fl.fracture_baseline(), fl.spec().fracture->image_scale);
      entry["fracture_image"] = png;
      // The same slice for ParaView, on the fracture grid: coverage, and the class of each
      // cell (0 grain, 1 fluid in pores, 2 open before injection, 3 opened by it).
      const coupling::FractureGrid& fs = fl.spec().fracture->grid;
      ImageData img;
      img.cells = {after.nx, after.ny, 1};
      const Vec3 h = (fs.hi - fs.lo).cwiseQuotient(Vec3(fs.n[0], fs.n[1], fs.n[2]));
      img.origin = {fs.lo.x(), fs.lo.y(), fs.lo.z() + fs.slice * h.z()};
      img.spacing = {h.x(), h.y(), h.z()};
      img.cell_data = {DataArray{"coverage", 1, after.coverage}};
      IntArray cls{"fracture_class", {}};
      const auto& before = fl.fracture_baseline().cls;
      for (std::size_t c = 0; c < after.cls.size(); ++c) {
        const bool open = after.cls[c] == coupling::CellClass::open_fluid;
        const bool was_open = before[c] == coupling::CellClass::open_fluid;
        cls.values.push_back(open ? (was_open ? 2 : 3) : after.cls[c] == coupling::CellClass::fluid ? 1 : 0);
      }
      img.cell_ints = {cls};
      write_vti(ctx_.dir / ("fracture_" + name_ + ".vti"), img);
    }
  }

  const FluidStage& fl_;
  const FluidStageSpec& stage_;
  const dem::DemSystem& dem_;
  const DemCase& case_;
  const RunContext& ctx_;
  std::string name_;
  double& seconds_;  // time spent in the end measures
  nlohmann::json figures_ = nlohmann::json::object();
};

}  // namespace

nlohmann::json DemScene::run_fluid_stage(std::size_t k, RunContext& ctx) {
  const StageSpec& s = case_.stages.at(k);
  Log& log = Log::get();
  const auto wall_start = StageClock::now();
  const double cpu_start = process_cpu_s();
  StageParts parts;
  const bool resuming = progress_.active && progress_.stage == static_cast<std::int64_t>(k);
  if (!resuming) begin_stage(k);
  ensure_fluid();
  FluidStage& fl = *fluid_;
  coupling::CoupledSystem& cs = fl.system();
  cs.reset_times();  // this stage's split only
  cs.set_freeze_particles(s.fluid.freeze_grains);
  StageProgress& pr = progress_;
  if (!resuming) {
    pr.entry["sigma_pa_before"] = dem::mean_stress_trace(*sys_);  // the paper's Sigma
    const dem::ParticleStore& p = sys_->particles();
    pr.start_ids.assign(p.id.begin(), p.id.end());
    for (const Vec3& x : p.x) pr.start_x.insert(pr.start_x.end(), {x.x(), x.y(), x.z()});
  }
  if (!resuming)
    for (const PressureControl& c : s.fluid.pressures) fl.start_ramp(c.boundary, c.pressure, sys_->time(), c.ramp_time);

  const double dt = cs.units().dt();
  const double t0 = pr.t0;
  const double t_end = t0 + s.until.time;  // fluid stages end on time (dem_case.cpp)
  const double record_dt = s.record_every > 0 ? s.record_every : (t_end - t0) / 200.0;
  const Index record_every = steps_per(record_dt, dt);
  const Index vtk_every = s.output_every > 0 ? steps_per(s.output_every, dt) : 0;

  // The inflow and storage of the last recorded row; taken from the rows so far, so that a
  // stage resumed from a checkpoint reports the same figures as the uninterrupted one.
  std::map<std::string, double> last_inflow;
  double last_storage = 0;
  const std::size_t n_boundaries = fl.pressure_names().size();
  if (!pr.rows.empty()) {
    const std::vector<double>& r = pr.rows.back();
    for (std::size_t b = 0; b < n_boundaries; ++b) last_inflow[fl.pressure_names()[b]] = r.at(1 + n_boundaries + b);
    last_storage = r.at(1 + 2 * n_boundaries);
  }
  std::vector<std::string> cols = {"time_s"};
  for (const std::string& n : fl.pressure_names()) cols.push_back("pressure_" + n + "_pa");
  for (const std::string& n : fl.pressure_names()) cols.push_back("inflow_" + n + "_m3s");
  cols.insert(cols.end(), {"storage_m3s", "kinetic_energy_j", "grains", "grains_displaced"});
  if (fl.measures_fracture())
    cols.insert(cols.end(), {"fracture_area_cells", "fracture_area_m2", "open_clusters", "fracture_branches",
                             "fracture_tips", "fracture_radial_reach", "fracture_angular_coverage", "fracture_dimension"});
  double mass_before = 0;  // the fluid mass before a recorded step (its storage rate)
  CsvRecorder csv(
      ctx.dir / ("fluid_" + s.name + ".csv"), cols, record_every, pr.rows,
      [&](const StepInfo& at) {
        const auto t_row = StageClock::now();
        double fracture_s = 0;
        last_inflow = fl.inflow();
        last_storage = fl.storage_rate(mass_before);
        std::vector<double> row = {at.t - t0};
        for (const std::string& nm : fl.pressure_names()) row.push_back(fl.pressure(nm));
        for (const std::string& nm : fl.pressure_names()) row.push_back(last_inflow.at(nm));
        row.insert(row.end(), {last_storage, kinetic_energy(), double(sys_->particles().size()),
                               double(displaced_grains(*sys_, pr))});
        if (fl.measures_fracture()) {
          const auto t_frac = StageClock::now();
          const coupling::FractureSlice after = fl.fracture_slice();
          const coupling::FractureArea a = coupling::fracture_area(fl.fracture_baseline(), after);
          const coupling::FracturePattern pat = opened_pattern(fl, s.fluid, *sys_, case_, after);
          row.insert(row.end(), {double(a.cells), a.m2, double(a.clusters_after), double(pat.branches),
                                 double(pat.tips), pat.radial_reach, pat.angular_coverage, pat.dimension});
          fracture_s = seconds_since(t_frac);
        }
        parts.fracture += fracture_s;
        parts.records += seconds_since(t_row) - fracture_s;
        return row;
      },
      [&] {
        const auto t = StageClock::now();
        mass_before = fl.fluid_mass();
        parts.records += seconds_since(t);
      });
  SnapshotRecorder vtk(vtk_every, [&] {
    const auto t = StageClock::now();
    write_vtk(ctx);
    write_fluid_vtk(ctx);
    parts.output += seconds_since(t);
  });
  FractureRecorder fracture(fl, s.fluid, *sys_, case_, ctx, s.name, parts.end_measures);
  std::vector<Recorder*> recorders = {&csv, &vtk};
  if (fl.measures_fracture()) recorders.push_back(&fracture);
  TimeReached time_end(t_end);
  EndCriterion* const ends[] = {&time_end};
  CoupledStepper stepper(fl, *sys_, s.name, t0, t_end - t0, parts.watchdog);
  Index& n = pr.steps;
  const Index n_start = n;
  const Index remapped_start = cs.remapped_total(), rebuilds_start = cs.map().full_rebuilds();
  const Index lists_start = sys_->rebuild_count();
  parts.setup = seconds_since(wall_start);
  const std::string reason = run_stage_loop(s.name, n, resuming, stepper, recorders, ends);
  const auto t_end_measures = StageClock::now();

  // After the fluid: plain DEM stages go on at the scene's step without fluid forces.
  sys_->set_time_step(dt_);
  auto& P = sys_->particles_mut();
  std::fill(P.ext_f.begin(), P.ext_f.end(), Vec3::Zero());
  std::fill(P.ext_torque.begin(), P.ext_torque.end(), Vec3::Zero());

  nlohmann::json entry = pr.entry;
  entry["end_reason"] = reason;
  entry["steps"] = n;
  entry["coupled_steps"] = n;
  entry["dem_substeps"] = cs.subcycling().substeps;
  entry["lbm_dt_s"] = dt;
  entry["tau"] = cs.units().tau();
  entry["simulated_time_s"] = sys_->time() - t0;
  nlohmann::json pj = nlohmann::json::object(), qj = nlohmann::json::object();
  double p_in = 0, q_in = 0, q_out = 0;
  std::string inlet;
  for (const std::string& nm : fl.pressure_names()) {
    pj[nm] = fl.pressure(nm);
    qj[nm] = last_inflow.count(nm) ? last_inflow.at(nm) : 0.0;
    if (inlet.empty() || fl.pressure(nm) > p_in) p_in = fl.pressure(nm), inlet = nm;
  }
  for (const std::string& nm : fl.pressure_names()) {
    const double q = last_inflow.count(nm) ? last_inflow.at(nm) : 0.0;
    if (nm == inlet) q_in = q;
    else q_out -= q;
  }
  // The fluid's real largest speed and cell Reynolds number (the stability report before
  // the run can only use the Bernoulli bound, far above a porous flow's speeds).
  double u_max = 0;
  for (int k = 0; k < cs.lattice().size().nz; ++k)  // a layer at a time: not 3 doubles a lattice cell at once
    for (const auto& u : cs.velocity(k, k + 1)) u_max = std::max(u_max, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
  entry["max_fluid_speed_m_s"] = u_max;
  entry["max_mach"] = cs.units().velocity_to_lattice(u_max) / std::sqrt(lbm::cs2);
  entry["max_cell_reynolds"] = u_max * cs.units().dx() / cs.units().nu();
  entry["pressures_pa"] = pj;
  entry["inflow_m3s"] = qj;
  entry["inlet"] = inlet;
  entry["inlet_pressure_pa"] = p_in;
  entry["inflow_rate_m3s"] = q_in;
  entry["outflow_rate_m3s"] = q_out;
  entry["storage_rate_m3s"] = last_storage;
  // Relative imbalance inflow - outflow - storage (round-off by construction: a check of
  // the bookkeeping) and the steadiness (outflow against inflow).
  entry["mass_balance_error"] = q_in != 0 ? std::fabs(q_in - q_out - last_storage) / std::fabs(q_in) : 0.0;
  entry["outflow_over_inflow"] = q_in != 0 ? q_out / q_in : 0.0;
  entry["measurements"] = measure();
  entry["grains_displaced"] = displaced_grains(*sys_, pr);
  for (const Recorder* r : recorders) r->summarize(entry);  // the fracture measures
  // The paper's figures of the last fluid stage, at the top of summary.json.
  if (ctx.summary) {
    nlohmann::json& top = *ctx.summary;
    for (const char* key : {"inlet_pressure_pa", "inflow_rate_m3s", "outflow_rate_m3s", "fracture_area_cells",
                            "fracture_area_m2", "fracture_branches", "fracture_tips", "fracture_radial_reach",
                            "fracture_angular_coverage", "fracture_dimension", "grains_displaced"})
      if (entry.contains(key)) top[key] = entry[key];
    top["sigma_pa"] = entry["sigma_pa_before"];
  }
  entry["grains_lost_total"] = sys_->lost_particles().size();
  // With the fracture recorder's end measures (pattern, images), timed in the loop's finish.
  parts.end_measures += seconds_since(t_end_measures);
  // Every second of the stage in one part: the coupled step's own parts, the stage's, and
  // what is in none of them as "other".
  const double wall_s = seconds_since(wall_start);
  entry["wall_time_s"] = wall_s;
  entry["cpu_time_s"] = process_cpu_s() - cpu_start;
  entry["steps_per_s"] = wall_s > 0 ? (n - n_start) / wall_s : 0.0;
  const coupling::StepTimes& st = cs.times();
  nlohmann::json split = {{"solid_fraction", st.solid_fraction}, {"solid_velocity", st.solid_velocity},
                          {"lbm", st.lbm},           {"forces", st.forces},
                          {"dem", st.dem},           {"setup", parts.setup},
                          {"records", parts.records}, {"fracture_area", parts.fracture},
                          {"watchdog", parts.watchdog}, {"output", parts.output},
                          {"end_measures", parts.end_measures}};
  double accounted = 0;
  for (const auto& [name, v] : split.items()) accounted += v.get<double>();
  split["other"] = wall_s - accounted;
  entry["time_split_s"] = split;
  entry["peak_rss_mib"] = peak_rss_mib();  // before the stage's checkpoint (the run's peak: top level)
  entry["psm_entries"] = cs.map().entries();
  entry["psm_shared_entries"] = cs.map().shared_entries();
  // what the stage's solid-fraction time went on
  entry["psm_remapped_per_step"] = n > n_start ? double(cs.remapped_total() - remapped_start) / double(n - n_start) : 0.0;
  entry["psm_full_rebuilds"] = cs.map().full_rebuilds() - rebuilds_start;
  entry["dem_list_rebuilds"] = sys_->rebuild_count() - lists_start;
  log.info("stage " + s.name + ": " + std::to_string(n) + " coupled steps (" + fmt("%.4g", sys_->time() - t0) +
           " s simulated, " + fmt("%.1f", wall_s) + " s wall), inflow " + fmt("%.4g", q_in) + " m^3/s at " +
           fmt("%.4g", p_in) + " Pa");
  progress_ = StageProgress{};
  return entry;
}

}  // namespace softsand::app
