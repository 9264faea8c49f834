#include "coupling/coupled_system.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <utility>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "dem/measure.hpp"
#include "dem/time_step.hpp"
#include "lbm/stream_collide.hpp"

namespace softsand::coupling {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

CouplingOptions checked(CouplingOptions o) {
  if (o.dem_substeps < 0) throw InputError("coupling: dem_substeps must be >= 0 (0: choose)");
  return o;
}

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}
std::vector<Vec3> unflat(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return out;
}

}  // namespace

CoupledSystem::CoupledSystem(dem::DemSystem dem, lbm::LatticeSize size, const lbm::LbmUnits& units,
                             lbm::CollisionParams collision, CouplingOptions options)
    : CoupledSystem(std::make_unique<dem::DemSystem>(std::move(dem)), nullptr, size, units, collision, options) {}

CoupledSystem::CoupledSystem(dem::DemSystem& dem, Borrow, lbm::LatticeSize size, const lbm::LbmUnits& units,
                             lbm::CollisionParams collision, CouplingOptions options)
    : CoupledSystem(nullptr, &dem, size, units, collision, options) {}

CoupledSystem::CoupledSystem(std::unique_ptr<dem::DemSystem> owned, dem::DemSystem* borrowed, lbm::LatticeSize size,
                             const lbm::LbmUnits& units, lbm::CollisionParams collision, CouplingOptions options)
    : owned_(std::move(owned)),
      dem_(owned_ ? owned_.get() : borrowed),
      lat_(std::make_unique<lbm::Lattice>(size, lbm::LatticeOptions{0, options.precision})),
      units_(units),
      collision_(collision),
      opt_(checked(options)),
      solver_(std::make_unique<lbm::Solver>(*lat_, collision)),  // validates tau and Lambda
      map_(*lat_, MapOptions{opt_.origin, units.dx(), opt_.samples, opt_.weighting, opt_.remap_distance}) {
  if (std::abs(units.tau() - collision.tau) > 1e-9 * collision.tau) {
    std::ostringstream m;
    m << "coupling: the collision tau " << collision.tau << " differs from the units' tau " << units.tau()
      << " (nu, dx, dt)";
    throw InputError(m.str());
  }
  for (int a = 0; a < 3; ++a)
    force_lattice_[std::size_t(a)] = units.force_density_to_lattice(opt_.body_force[std::size_t(a)]);
  solver_->set_body_force(force_lattice_);
  SubcyclingInput in;
  in.dt_lbm = units.dt();
  in.dx = units.dx();
  in.substeps = opt_.dem_substeps;
  const auto& p = dem_->particles();
  if (!p.empty()) {
    const dem::RadiusStats rs = dem::radius_stats(p.radius);
    const double rmin = rs.min;
    // The material-based estimate (the system-based one refuses equal radii whose mean
    // rounds below the minimum: dem bug reported); rmean >= rmin by construction here.
    const double rmean = std::max(rmin, rs.mean);
    const dem::TimeStepReport ts = dem::recommend_time_step(dem_->materials(), rmin, rmean);
    in.dt_dem_recommended = ts.recommended;
    in.dt_dem_limit = ts.limit;
    in.min_diameter = 2 * rmin;
    in.mean_diameter = 2 * rs.mean;
  } else {
    in.dt_dem_recommended = units.dt();
    in.mean_diameter = units.dx() * 6;  // no particles: nothing to resolve
  }
  sub_ = plan_subcycling(in);
  dem_->set_time_step(sub_.dt_dem);
  dem_->enable_external_forces();
}

void CoupledSystem::lbm_step() {
  // lbm::step with the PSM kernels (psm_stream_collide: the branch-free dense one, the
  // exact per-entry one for cells with three or more entries), then the parity flip.
  const PsmTables tables = map_.tables();
  const bool forced = force_lattice_[0] != 0 || force_lattice_[1] != 0 || force_lattice_[2] != 0;
  if (!lat_->finalized()) lat_->finalize();
  std::visit(
      [&](const auto& base, const auto& solid) {
        using Base = std::decay_t<decltype(base)>;
        using Solid = std::decay_t<decltype(solid)>;
        const double from = opt_.relax_fully_covered ? psm_interior_b : psm_interior_off;
        const PsmDense<Base, Solid> op{.base = base, .t = tables, .solid = solid, .interior_from = from};
        const Psm<Base, Solid> exact{.base = base, .t = tables, .solid = solid, .interior_from = from};
        const auto go = [&](const auto& force) {
          lbm::apply_boundaries(*lat_, force);
          psm_stream_collide(*lat_, op, exact, force, map_.force_partials());
          lat_->advance();
        };
        if (forced)
          go(lbm::UniformForce{force_lattice_[0], force_lattice_[1], force_lattice_[2]});
        else
          go(lbm::NoForce{});
      },
      lbm::make_collision(collision_), solid_policy(opt_.solid_collision, collision_.tau));
  solver_->set_steps_done(solver_->steps_done() + 1);
}

void CoupledSystem::step() {
  auto t0 = Clock::now();
  remapped_ += map_.update(dem_->particles(), collision_.tau);  // 1. solid fractions where moved
  times_.solid_fraction += seconds_since(t0);
  t0 = Clock::now();
  map_.set_solid_velocities(dem_->particles(), units_.dt());  // 2. v, omega for u_s in the kernel
  times_.solid_velocity += seconds_since(t0);

  t0 = Clock::now();
  lbm_step();                                          // 3. LBM with PSM
  times_.lbm += seconds_since(t0);

  t0 = Clock::now();                                   // 4. forces to the DEM
  const double scale = units_.rho() * std::pow(units_.dx(), 4) / (units_.dt() * units_.dt());
  map_.sum_forces(scale, force_, torque_);
  dem_->set_external_forces(force_, torque_);  // (no neighbour rebuild: the grains did not move)
  times_.forces += seconds_since(t0);

  t0 = Clock::now();                                   // 5. DEM sub-steps, forces held
  if (!opt_.freeze_particles) dem_->run(sub_.substeps);
  times_.dem += seconds_since(t0);
  ++steps_;
}

void CoupledSystem::run(Index steps, Index check_every) {
  for (Index s = 0; s < steps; ++s) {
    step();
    if ((check_every > 0 && steps_ % check_every == 0) || s + 1 == steps) solver_->check();
  }
}

Vec3 CoupledSystem::fluid_reaction() const {
  const auto g = map_.fluid_momentum_gain();
  const double scale = units_.rho() * std::pow(units_.dx(), 4) / (units_.dt() * units_.dt());
  return Vec3(g[0], g[1], g[2]) * scale;
}

std::vector<std::array<double, 3>> CoupledSystem::velocity(int k0, int k1) const {
  const auto& s = lat_->size();
  const std::size_t layers = std::size_t(std::max(0, k1 - k0));
  std::vector<std::array<double, 3>> out(layers * std::size_t(s.ny) * std::size_t(s.nx));
  const double vs = units_.lattice_speed();
  lat_->with_storage([&](auto tag) {
    using S = typename decltype(tag)::type;
    const lbm::ConstSlotsOf<S> post = std::as_const(*lat_).post_collision<S>();
    parallel_for(layers * std::size_t(s.ny), [&](std::size_t kj) {
      const int k = k0 + int(kj / std::size_t(s.ny)), j = int(kj % std::size_t(s.ny));
      for (int i = 0; i < s.nx; ++i) {
        const Index n = lat_->index(i, j, k);
        double c[lbm::Q];
        for (int q = 0; q < lbm::Q; ++q) c[q] = post(q, n);
        double rho, ux, uy, uz;
        lbm::moments(c, -force_lattice_[0], -force_lattice_[1], -force_lattice_[2], rho, ux, uy, uz);
        out[kj * std::size_t(s.nx) + std::size_t(i)] = {ux * vs, uy * vs, uz * vs};
      }
    });
  });
  return out;
}

std::vector<double> CoupledSystem::pressure(int k0, int k1) const {
  const auto& s = lat_->size();
  std::vector<double> out;
  out.reserve(std::size_t(std::max(0, k1 - k0)) * std::size_t(s.ny) * std::size_t(s.nx));
  lat_->with_storage([&](auto tag) {
    using S = typename decltype(tag)::type;
    const lbm::ConstSlotsOf<S> post = std::as_const(*lat_).post_collision<S>();
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < s.ny; ++j)
        for (int i = 0; i < s.nx; ++i) {
          const Index n = lat_->index(i, j, k);
          double rho = 0;
          for (int q = 0; q < lbm::Q; ++q) rho += post(q, n);
          out.push_back(units_.density_to_pressure(rho));
        }
  });
  return out;
}

void CoupledSystem::save(Checkpoint& cp) const {
  // Written slab by slab from the lattice while the checkpoint is saved: never a whole copy.
  const lbm::Lattice* lat = lat_.get();
  // The populations as stored (lattice.hpp): f in double, f - w in single; the precision
  // says which, and a restart in the other one is refused.
  cp.put_text("coupling.precision", lbm::precision_name(lat->precision()));
  cp.put_source("coupling.populations", lat->population_values(),
                [lat](std::size_t begin, std::span<double> out) { lat->save_populations(begin, out); });
  // The solid fraction too, a few layers a slab (the same bits as the whole; a whole copy
  // was 16 MiB of heleshaw_paper's peak memory).
  const ParticleMap* map = &map_;
  cp.put_source("coupling.solid_fraction", std::size_t(lat->size().cells()),
                [map](std::size_t begin, std::span<double> out) { map->cell_solid_fraction(begin, out); });
  cp.put_scalar_int("coupling.steps", steps_);
  cp.put_scalar_int("coupling.lbm_steps", solver_->steps_done());
  cp.put("coupling.mapped_positions", flat(map_.mapped_positions()));
  const auto& p = dem_->particles();
  cp.put("coupling.ext_f", flat(p.ext_f));
  cp.put("coupling.ext_torque", flat(p.ext_torque));
  cp.put("coupling.hydro_force", flat(force_));
  cp.put("coupling.hydro_torque", flat(torque_));
  put_dem_state(cp, "dem.", dem_->state());
}

void CoupledSystem::restore(const Checkpoint& cp) {
  // Checkpoints from before the single-precision option hold no precision: they are double.
  const std::string saved = cp.has("coupling.precision") ? cp.text("coupling.precision") : "double";
  if (saved != lbm::precision_name(lat_->precision()))
    throw InputError("the checkpoint's populations are stored in " + saved + " precision, but this lattice stores " +
                     lbm::precision_name(lat_->precision()) + " precision: restart with the precision the run was "
                     "written in (" + saved + ")");
  if (cp.real_size("coupling.populations") != lat_->population_values())
    throw InputError("lattice checkpoint has " + std::to_string(cp.real_size("coupling.populations")) +
                     " populations, expected " + std::to_string(lat_->population_values()));
  cp.read_reals("coupling.populations",
                [&](std::size_t begin, std::span<const double> v) { lat_->load_populations(begin, v); });
  steps_ = cp.scalar_int("coupling.steps");
  solver_->set_steps_done(cp.scalar_int("coupling.lbm_steps"));
  dem_->set_state(get_dem_state(cp, "dem."));
  const auto ef = unflat(cp.reals("coupling.ext_f")), et = unflat(cp.reals("coupling.ext_torque"));
  if (ef.size() != dem_->particles().size() || et.size() != dem_->particles().size())
    throw InputError("coupling checkpoint: external forces do not match the particles");
  dem_->set_external_forces(ef, et);  // as set_state left the lists: no rebuild, as in the run that wrote it
  force_ = unflat(cp.reals("coupling.hydro_force"));
  torque_ = unflat(cp.reals("coupling.hydro_torque"));
  map_.restore(dem_->particles(), unflat(cp.reals("coupling.mapped_positions")), collision_.tau);
}

std::string CoupledSystem::report() const {
  std::ostringstream t;
  t.precision(5);
  t << sub_.text;
  t << "coupling: PSM (Noble-Torczynski) around " << lbm::to_string(collision_.kind) << ", tau = " << collision_.tau
    << ", weighting " << to_string(opt_.weighting) << ", solid collision " << to_string(opt_.solid_collision)
    << (opt_.relax_fully_covered ? " (fully covered cells: stress relaxed)" : " (in every cell)")
    << ", solid fraction sampled " << opt_.samples << "^3 per cut cell\n";
  t << "coupling: lattice " << lat_->size().nx << " x " << lat_->size().ny << " x " << lat_->size().nz
    << ", dx = " << units_.dx() << " m; no lubrication correction (gaps below one cell under-resolved)\n";
  return t.str();
}

void CoupledSystem::check_fluid() const {
  lbm::WatchdogReport rep = solver_->scan();
  if (rep.ok) return;
  // The fluid solver sees populations only; what the coupling knows about the cell tells a
  // drift in covered cells or at a boundary from a blow-up of the open flow.
  const lbm::Lattice& lat = *lat_;
  const Index n = lat.index(rep.i, rep.j, rep.k);
  const ParticleMap::Coverage c = map_.coverage(n);
  std::ostringstream m;
  m << rep.message << ". The cell ";
  if (c.grains > 0)
    m << "is covered by " << c.grains << (c.grains == 1 ? " grain" : " grains") << " (solid fraction "
      << c.solid_fraction << ")";
  else
    m << "is open fluid (no grain covers it)";
  std::vector<std::string> borders;
  for (int q = 1; q < lbm::Q; ++q) {
    const lbm::Flag f = lat.flag_at(n + lat.offset(q));
    if (f == lbm::fluid_flag) continue;
    const std::string& name = lat.boundary(f).name;
    if (std::find(borders.begin(), borders.end(), name) == borders.end()) borders.push_back(name);
  }
  if (borders.empty()) {
    m << " and borders no boundary";
  } else {
    m << " and borders the boundary";
    for (std::size_t b = 0; b < borders.size(); ++b) m << (b == 0 ? " '" : ", '") << borders[b] << "'";
  }
  rep.message = m.str();
  throw lbm::WatchdogError(std::move(rep));
}

}  // namespace softsand::coupling
