#include "apps/fluid_stage.hpp"

#include "apps/case_words.hpp"
#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "coupling/wall_cells.hpp"
#include "lbm/flux.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace softsand::app {

namespace {

int substeps_for(const FluidSpec& spec, double dt_lbm, double dem_dt) {
  if (spec.dem_substeps > 0) return spec.dem_substeps;
  // The fewest DEM steps per LBM step that keep the DEM step at or below the scene's (which
  // allows for the cohesive overlaps, unlike the bare material estimate).
  return std::max(1, int(std::ceil(dt_lbm / dem_dt * (1 - 1e-12))));
}

}  // namespace

FluidPlan plan_fluid(const FluidSpec& spec, double dem_dt, double min_diameter, double mean_diameter,
                     std::size_t grains, const std::vector<double>& stage_pressures) {
  const lbm::LbmUnits units = lbm::LbmUnits::from_dt(spec.dx, spec.dt, spec.viscosity / spec.density, spec.density);
  std::vector<double> p = stage_pressures;
  bool extrapolated = false, open = false;
  for (const FluidBoundarySpec& b : spec.boundaries)
    if (b.kind == lbm::BoundaryKind::pressure) {
      p.push_back(b.pressure);
      open = true;
      extrapolated = extrapolated || b.extrapolate_velocity;
    }
  double dp = 0;
  if (!p.empty()) dp = *std::max_element(p.begin(), p.end()) - std::min(0.0, *std::min_element(p.begin(), p.end()));
  lbm::StabilityInput si;
  si.collision = spec.collision;
  si.max_pressure_difference = dp;
  si.max_velocity = spec.expected_velocity;
  si.pressure_boundaries = open;
  si.extrapolated_velocity = extrapolated;
  FluidPlan plan{units, lbm::assess_stability(units, si), {}, 0, dp, ""};

  coupling::SubcyclingInput in;
  in.dt_lbm = units.dt();
  in.dt_dem_recommended = dem_dt;
  in.substeps = substeps_for(spec, units.dt(), dem_dt);
  in.dx = spec.dx;
  in.min_diameter = min_diameter > 0 ? min_diameter : 6 * spec.dx;
  in.mean_diameter = mean_diameter > 0 ? mean_diameter : 6 * spec.dx;
  plan.subcycling = coupling::plan_subcycling(in);

  const lbm::LatticeSize size{spec.cells[0], spec.cells[1], spec.cells[2]};
  // Memory during the coupled steps (heleshaw_paper, 1 thread: 447.8 MiB estimated with a
  // checkpoint against a measured peak RSS of 489.7 MiB in a 102-step restart, 2026-12-25):
  //  * the lattice (populations, flags, link lists);
  //  * the coupling's count and first slot per padded cell, and its (cell, grain) entries
  //    with their kernel slots: about the cells of a sphere one cell larger than the grain,
  //    times 1.11 (both Hele-Shaw cases, 6.1 cells per diameter: 211 a grain measured
  //    against 190 from the sphere);
  //  * (the VTK slices and the summary's largest speed take the fields a layer at a time);
  //  * the process itself: code and libraries, 26 MiB (`softsand check`'s own peak).
  const double cells = double(size.cells());
  const double entries_per_grain =
      1.11 * std::numbers::pi / 6 * std::pow(plan.subcycling.cells_per_diameter + 1.0, 3);
  const double bytes_per_entry = double(coupling::ParticleMap::bytes_per_entry);
  constexpr double bytes_per_grain = 400;  // mapped position, velocities set, forces and torques
  constexpr double process_bytes = 26.0 * 1048576.0;
  const double tables = double(lbm::padded_cells(size)) * double(coupling::ParticleMap::bytes_per_padded_cell) +
                        double(grains) * (entries_per_grain * bytes_per_entry + bytes_per_grain);
  // Faces whose last boundary is a no-slip wall are bounced in the kernel: no links.
  std::array<bool, 6> bounced{};
  for (const FluidBoundarySpec& b : spec.boundaries)
    for (const lbm::Face f : b.faces) bounced[std::size_t(f)] = b.kind == lbm::BoundaryKind::no_slip;
  const double lattice_bytes = double(lbm::memory_estimate(size, spec.precision, bounced));
  plan.memory_bytes = std::size_t(lattice_bytes + tables + process_bytes);
  // A checkpoint writes the populations and the solid fraction in slabs (core/checkpoint.cpp,
  // CoupledSystem::save); the solid fraction's slab is computed for whole layers: two slabs
  // and a layer.
  const double layer = double(size.nx) * double(size.ny);
  plan.peak_memory_bytes =
      plan.memory_bytes +
      std::size_t((2.0 * double(Checkpoint::slab_values) + std::min(cells, layer)) * sizeof(double));

  std::ostringstream t;
  t.precision(4);
  t << "fluid: rho " << spec.density << " kg/m^3, mu " << spec.viscosity << " Pa s (nu " << units.nu()
    << " m^2/s), lattice " << size.nx << " x " << size.ny << " x " << size.nz << " = " << double(size.cells())
    << " cells, dx " << spec.dx << " m, populations in " << lbm::precision_name(spec.precision) << " precision\n";
  t << plan.stability.text(collision_key_words);
  t << plan.subcycling.text;
  t << "fluid memory: " << double(plan.memory_bytes) / 1048576.0 << " MiB during the steps (lattice "
    << lattice_bytes / 1048576.0 << " MiB, coupling tables " << tables / 1048576.0
    << " MiB), peak " << double(plan.peak_memory_bytes) / 1048576.0 << " MiB while a checkpoint is written\n";
  plan.text = t.str();
  lbm::enforce(plan.stability, spec.stability, collision_key_words);
  return plan;
}

FluidStage::FluidStage(const FluidSpec& spec, const FluidPlan& plan, dem::DemSystem& dem, const WallLookup& walls)
    : spec_(spec) {
  const lbm::LatticeSize size{spec.cells[0], spec.cells[1], spec.cells[2]};
  coupling::CouplingOptions opt;
  opt.origin = spec.lo;
  opt.samples = spec.samples;
  opt.remap_distance = spec.remap_distance;
  opt.weighting = spec.weighting;
  opt.solid_collision = spec.solid_collision;
  opt.relax_fully_covered = spec.relax_fully_covered;
  opt.precision = spec.precision;
  opt.dem_substeps = plan.subcycling.substeps;
  const lbm::CollisionParams cp{spec.collision, plan.units.tau(), spec.trt_lambda};
  sys_ = std::make_unique<coupling::CoupledSystem>(dem, coupling::CoupledSystem::Borrow{}, size, plan.units, cp, opt);

  lbm::Lattice& lat = sys_->lattice();
  const double dx = spec.dx;
  auto centre = [&](int i, int j, int k) {
    return Vec3(spec.lo.x() + (i + 0.5) * dx, spec.lo.y() + (j + 0.5) * dx, spec.lo.z() + (k + 0.5) * dx);
  };
  for (const FluidBoundarySpec& b : spec.boundaries) {
    lbm::BoundaryCondition bc;
    bc.name = b.name;
    bc.kind = b.kind;
    bc.rho = plan.units.pressure_to_density(b.pressure);
    bc.extrapolate_velocity = b.extrapolate_velocity;
    const lbm::Flag id = lat.add_boundary(bc);
    ids_[b.name] = id;
    if (b.kind == lbm::BoundaryKind::pressure) {
      pressure_names_.push_back(b.name);
      pressure_[b.name] = b.pressure;
    }
    for (const lbm::Face f : b.faces) lat.set_face(f, id);
    if (b.inside) {
      const dem::Region r = b.inside->build();
      lat.mark(id, [&](int i, int j, int k) { return r.contains(centre(i, j, k)); });
    }
    if (b.outside) {
      const dem::Region r = b.outside->build();
      lat.mark(id, [&](int i, int j, int k) { return !r.contains(centre(i, j, k)); });
    }
    std::vector<const dem::Wall*> planes;
    for (const std::string& name : b.behind_walls)
      for (const dem::Wall* w : walls(name)) {
        if (!coupling::has_back_side(*w))
          throw InputError("fluid boundary '" + b.name + "': behind_walls needs plane, rectangle or octagon walls; '" +
                           name + "' is a cylinder (use an inside/outside region)");
        planes.push_back(w);
      }
    coupling::mark_behind_walls(lat, id, spec.lo, dx, planes);
  }
  sys_->geometry_changed();
  lat.set_equilibrium(1.0, {0, 0, 0});
  if (spec.fracture) {
    grid_ = spec.fracture->grid;
    before_ = fracture_slice();
  }
}

coupling::FractureSlice FluidStage::fracture_slice() const {
  const auto& P = sys_->dem().particles();
  return coupling::measure_slice(*grid_, P.x, P.radius);
}

coupling::FractureArea FluidStage::fracture_area() const {
  return coupling::fracture_area(*before_, fracture_slice());
}

double FluidStage::pressure(const std::string& name) const { return pressure_.at(name); }

void FluidStage::set_pressure(const std::string& name, double p) {
  pressure_.at(name) = p;
  sys_->lattice().set_boundary_density(ids_.at(name), sys_->units().pressure_to_density(p));
}

void FluidStage::start_ramp(const std::string& name, double to, double t0, double duration) {
  if (duration <= 0) {
    ramps_.erase(name);
    set_pressure(name, to);
    return;
  }
  ramps_[name] = Ramp{pressure(name), to, t0, duration};
}

void FluidStage::apply_ramps(double t) {
  for (const auto& [name, r] : ramps_) {
    const double a = std::clamp((t - r.t0) / r.duration, 0.0, 1.0);
    set_pressure(name, r.from + a * (r.to - r.from));
  }
}

std::map<std::string, double> FluidStage::inflow() const {
  const std::vector<double> q = lbm::boundary_inflow(sys_->lattice());
  const lbm::LbmUnits& u = sys_->units();
  const double to_m3s = std::pow(u.dx(), 3) / u.dt();  // lattice mass per step / rho -> m^3/s
  std::map<std::string, double> out;
  for (const std::string& name : pressure_names_) out[name] = q.at(ids_.at(name)) * to_m3s;
  return out;
}

double FluidStage::fluid_mass() const { return lbm::fluid_mass(sys_->lattice()); }

double FluidStage::storage_rate(double mass_before) const {
  const lbm::LbmUnits& u = sys_->units();
  return (fluid_mass() - mass_before) * std::pow(u.dx(), 3) / u.dt();
}

FluidStage::Slice FluidStage::slice(int k) const {
  const auto& s = sys_->lattice().size();
  // Layer k only: the whole fields would hold 5 doubles a lattice cell for one layer's image.
  Slice out;
  out.pressure = sys_->pressure(k, k + 1);
  out.velocity = sys_->velocity(k, k + 1);
  out.solid = sys_->solid_fraction(k, k + 1);
  // Boundary cells carry no fluid state: their pressure is the boundary's (inlet, outlet)
  // and their velocity zero, so that the image shows what the fluid sees.
  const lbm::Lattice& lat = sys_->lattice();
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      const lbm::Flag f = lat.flag(i, j, k);
      if (f == lbm::fluid_flag) continue;
      const std::size_t c = std::size_t(i) + std::size_t(s.nx) * std::size_t(j);
      const lbm::BoundaryCondition& bc = lat.boundary(f);
      out.pressure[c] = bc.kind == lbm::BoundaryKind::pressure ? sys_->units().density_to_pressure(bc.rho) : 0.0;
      out.velocity[c] = {0, 0, 0};
    }
  return out;
}

void FluidStage::save(Checkpoint& ck) const {
  sys_->save(ck);
  std::vector<double> p, r;
  for (const std::string& n : pressure_names_) {
    p.push_back(pressure_.at(n));
    const auto it = ramps_.find(n);
    if (it == ramps_.end()) r.insert(r.end(), {0, 0, 0, -1});
    else r.insert(r.end(), {it->second.from, it->second.to, it->second.t0, it->second.duration});
  }
  ck.put("fluid/pressures", p);
  ck.put("fluid/ramps", r);
  if (before_) ck.put("fluid/fracture_baseline", before_->coverage);
}

void FluidStage::restore(const Checkpoint& ck) {
  sys_->restore(ck);
  const auto& p = ck.reals("fluid/pressures");
  const auto& r = ck.reals("fluid/ramps");
  if (p.size() != pressure_names_.size() || r.size() != 4 * p.size())
    throw InputError("checkpoint: the fluid boundaries do not match the case");
  ramps_.clear();
  for (std::size_t i = 0; i < p.size(); ++i) {
    set_pressure(pressure_names_[i], p[i]);
    if (r[4 * i + 3] >= 0) ramps_[pressure_names_[i]] = Ramp{r[4 * i], r[4 * i + 1], r[4 * i + 2], r[4 * i + 3]};
  }
  // The baseline is the pack before injection, not the restored one.
  if (grid_) before_ = coupling::classify_slice(*grid_, ck.reals("fluid/fracture_baseline"));
}

}  // namespace softsand::app
