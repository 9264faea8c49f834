#include "apps/fluid_case.hpp"

#include "apps/text_format.hpp"
#include "core/error.hpp"
#include "lbm/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <unistd.h>

namespace softsand::app {

namespace {

Vec3 vec(const std::vector<double>& v) { return Vec3(v[0], v[1], v[2]); }

// Installed memory of the machine (0 when unknown): a lattice that needs more can never run.
double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

std::string mib(double bytes) { return fmt("%.4g MiB", bytes / 1048576.0); }

// Gauge pressures up to 1 GPa either way: far beyond any injection, and a bound that `check`
// and `run` share (check's stability report refused -1e300 Pa that run accepted).
const Range kGaugeRange = Range::closed(-1e9, 1e9);

// The case's words for lbm::Face, in its order.
const std::vector<std::string> face_names = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};

FluidBoundarySpec read_boundary(ConfigNode b, const std::vector<std::string>& wall_names) {
  FluidBoundarySpec s;
  s.name = b.text("name", "name of the boundary (stages set its pressure by this name)");
  const std::string kind = b.which_of({"no_slip", "pressure"}, "fluid boundary condition");
  s.kind = kind == "pressure" ? lbm::BoundaryKind::pressure : lbm::BoundaryKind::no_slip;
  ConfigNode k = b.child(kind, "boundary condition parameters");
  if (s.kind == lbm::BoundaryKind::pressure) {
    s.pressure = k.quantity("value", dim::pressure, 0.0, kGaugeRange, "gauge pressure held at the boundary");
    s.extrapolate_velocity =
        k.boolean("extrapolate_velocity", false,
                  "extrapolate the normal velocity into the boundary (accurate for diverging flow; a zero "
                  "gradient, the default, is more robust near tau = 1/2)");
  } else {
    k.boolean("at_rest", true, "half-way bounce-back at rest");
  }
  k.finish();
  for (const std::string& f : b.choice_list("faces", face_names, "faces of the lattice box that carry this boundary"))
    s.faces.push_back(lbm::Face(std::find(face_names.begin(), face_names.end(), f) - face_names.begin()));
  s.inside = read_optional_region(b, "inside", "cells whose centre lies inside this region");
  s.outside = read_optional_region(b, "outside", "cells whose centre lies outside this region");
  s.behind_walls = b.choice_list("behind_walls", wall_names,
                                 "cells behind any of these plane, rectangle or octagon walls, where the walls are "
                                 "when the first fluid stage starts (e.g. outside a compacted octagon)");
  b.document("behind_walls", "list of: names of walls");
  if (s.faces.empty() && !s.inside && !s.outside && s.behind_walls.empty())
    b.fail("faces", "a boundary needs faces, an 'inside' or 'outside' region, or behind_walls");
  b.finish();
  return s;
}

FractureSpec read_fracture(ConfigNode f, const Vec3& lo, const Vec3& hi) {
  FractureSpec spec;
  coupling::FractureGrid& s = spec.grid;
  s.lo = vec(f.quantity_vector("lo", 3, dim::length, {lo.x(), lo.y(), lo.z()}, "lower corner of the grid"));
  s.hi = vec(f.quantity_vector("hi", 3, dim::length, {hi.x(), hi.y(), hi.z()}, "upper corner of the grid"));
  f.document("lo", {}, "the lattice's lo");
  f.document("hi", {}, "the lattice's hi");
  for (int a = 0; a < 3; ++a)
    if (!(s.hi[a] > s.lo[a])) f.fail("hi", "every coordinate of hi must exceed lo");
  const auto n = f.quantity_vector("cells", 3, dim::none, {500, 500, 8}, "grid cells per axis (the paper: 500 500 8)");
  for (int a = 0; a < 3; ++a) {
    if (!(n[std::size_t(a)] >= 1 && n[std::size_t(a)] <= 20000 && std::floor(n[std::size_t(a)]) == n[std::size_t(a)]))
      f.fail("cells", "cell counts must be whole numbers from 1 to 20000");
    s.n[std::size_t(a)] = int(n[std::size_t(a)]);
  }
  s.slice = int(f.integer("slice", s.n[2] / 2, Range::closed(0, s.n[2] - 1),
                          "the z slice measured (the paper: 4 of 8)"));
  f.document("slice", {}, "cells[2] / 2", "[0, cells[2] - 1]");
  s.fluid_below = f.number("fluid_below", 0.2, Range::open(0.0, 1.0), "cells covered less than this are fluid");
  s.min_cluster = int(f.integer("min_cluster", 10, Range::closed(0, 1e9),
                                "fluid clusters with more cells than this are open space (fracture)"));
  s.connectivity = f.choice("connectivity", {"4", "8"}, "4",
                            "cells of a cluster share an edge (4) or an edge or corner (8)") == "8"
                       ? coupling::Connectivity::eight
                       : coupling::Connectivity::four;
  spec.image_scale = int(f.integer("image_scale", 2, Range::closed(1, 16), "PNG pixels per grid cell"));
  f.finish();
  return spec;
}

}  // namespace

std::optional<FluidSpec> load_fluid_spec(ConfigNode& root, const Vec3& domain_lo, const Vec3& domain_hi,
                                         const std::vector<std::string>& wall_names) {
  std::optional<ConfigNode> section =
      root.optional_child("fluid", "resolved fluid (LBM, D3Q19) coupled to the grains in stages with fluid: true");
  if (!section || !root.has("fluid")) return std::nullopt;
  ConfigNode& f = *section;
  FluidSpec s;
  s.density = f.quantity("density", dim::density, 1000.0, Range::positive(), "fluid density");
  s.viscosity = f.quantity("viscosity", dim::pressure * dim::time, Range::closed(1e-7, 1e4),
                           "dynamic viscosity (from below any gas's to well above honey's)");
  s.precision = f.choice("precision", {"double", "single"}, "double",
                         "population storage: single stores each as a float of its deviation from the rest "
                         "weight (half the memory and traffic; arithmetic stays double; lbm/README.md)") == "single"
                    ? lbm::Precision::single_precision
                    : lbm::Precision::double_precision;

  ConfigNode l = f.child("lattice", "the lattice box and spacing (cubic cells)");
  s.dx = l.quantity("spacing", dim::length, Range::positive(), "cell size dx");
  s.lo = vec(l.quantity_vector("lo", 3, dim::length, {domain_lo.x(), domain_lo.y(), domain_lo.z()},
                               "lower corner of the lattice box (default: the domain's)"));
  s.hi = vec(l.quantity_vector("hi", 3, dim::length, {domain_hi.x(), domain_hi.y(), domain_hi.z()},
                               "upper corner of the lattice box (default: the domain's)"));
  l.document("lo", {}, "the domain's lo");
  l.document("hi", {}, "the domain's hi");
  double cells = 1;
  for (int a = 0; a < 3; ++a) {
    const double n = (s.hi[a] - s.lo[a]) / s.dx;
    if (!(n >= 1)) l.fail("hi", "the lattice box must be at least one cell wide on every axis");
    // Checked before the cell count is converted to an int (a 1 nm spacing overflowed it).
    constexpr double max_per_axis = 1 << 20;
    if (n > max_per_axis)
      l.fail("spacing", "the lattice box is " + fmt("%.4g", n) + " cells along " + "xyz"[a] +
                            "; at most " + std::to_string(int(max_per_axis)) + " per axis (use a coarser spacing)");
    cells *= std::round(n);
    // Whole cells only: a wall half-way between the last cell and the ghost layer must sit
    // where the case puts it (the Hele-Shaw plates at the box faces).
    if (std::fabs(n - std::round(n)) > 1e-6 * n)
      l.fail("spacing", "the lattice box must hold a whole number of cells on every axis (got " + std::to_string(n) +
                            " along " + "xyz"[a] + ")");
    s.cells[std::size_t(a)] = int(std::lround(n));
  }
  // One D3Q19 population set is at least 76 bytes a cell (single precision); the exact
  // estimate is taken only where it cannot overflow size_t.
  const double need =
      cells * 76.0 > 1e18 ? cells * 76.0 : double(lbm::memory_estimate({s.cells[0], s.cells[1], s.cells[2]}, s.precision));
  if (const double have = physical_memory_bytes(); have > 0 && need > have)
    l.fail("spacing", "the lattice of " + std::to_string(s.cells[0]) + " x " + std::to_string(s.cells[1]) + " x " +
                          std::to_string(s.cells[2]) + " = " + fmt("%.3g", cells) + " cells needs " + mib(need) +
                          ", more than this machine's " + mib(have) +
                          " of memory (memory scales with spacing^-3: use a coarser spacing or a smaller box)");
  l.finish();

  // The operators' names from their table (lbm/collision_table.hpp); an unknown name is
  // refused here with the file, line and key, and only the kind goes on.
  s.collision = *lbm::collision_kind(f.choice("collision", lbm::collision_names(), to_string(lbm::CollisionKind::trt),
                                              "LBM collision operator (PSM wraps it)"));
  s.trt_lambda = f.number("trt_lambda", 3.0 / 16.0, Range::positive(), "TRT magic parameter Lambda");
  const std::string time_by = f.which_of({"tau", "dt"}, "how the LBM time step is set");
  if (time_by == "tau") {
    s.tau = f.number("tau", Range::open(0.5, 10.0), "relaxation time; dt = (tau - 1/2) dx^2 / (3 nu)");
    const double nu = s.viscosity / s.density;
    s.dt = (s.tau - 0.5) * s.dx * s.dx / (3 * nu);
  } else {
    s.dt = f.quantity("dt", dim::time, Range::positive(), "LBM time step; tau = 1/2 + 3 nu dt / dx^2");
    const double nu = s.viscosity / s.density;
    s.tau = 0.5 + 3 * nu * s.dt / (s.dx * s.dx);
  }
  s.weighting = f.choice("weighting", {"noble_torczynski", "solid_fraction"}, "noble_torczynski",
                         "PSM weighting B(eps, tau): Noble-Torczynski, or B = eps") == "solid_fraction"
                    ? coupling::Weighting::solid_fraction
                    : coupling::Weighting::noble_torczynski;
  {
    const std::string sc = f.choice("solid_collision",
                                    {"nonequilibrium_bounce_back", "superposition", "solid_equilibrium_bounce_back"},
                                    "nonequilibrium_bounce_back",
                                    "PSM solid collision (Owen et al. 2011): SC1 Noble-Torczynski, SC2, SC3 (SC3: the "
                                    "smallest drag error on fixed grains, unstable for light moving grains)");
    s.solid_collision = sc == "superposition"                    ? coupling::SolidCollision::superposition
                        : sc == "solid_equilibrium_bounce_back" ? coupling::SolidCollision::solid_equilibrium_bounce_back
                                                                : coupling::SolidCollision::nonequilibrium_bounce_back;
  }
  s.relax_fully_covered =
      f.choice("fully_covered", {"relax_stress", "solid_collision"}, "relax_stress",
               "cells inside a grain (B = 1): their stress decays 2% a step, so that their density follows the "
               "fluid around the grain (coupling/psm_solid_collision.hpp), or solid_collision in them too (the "
               "published operator; a spinning grain or one cutting a plate then drifts their density)") ==
      "relax_stress";
  s.samples = int(f.integer("samples", 6, Range::closed(1, 32), "solid-fraction sub-samples per axis in cut cells"));
  s.remap_distance = f.number("remap_distance", 0.05, Range::closed(0.0, 0.5),
                              "a grain's cell cover is recomputed once it has moved this far (cells) since it "
                              "was last mapped; 0: after any motion (exact, and the costliest part of a step)");
  s.dem_substeps = int(f.integer("dem_substeps", 0, Range::closed(0, 1e6),
                                 "DEM steps per LBM step (0: the fewest that keep the DEM step at or below the "
                                 "scene's)"));
  s.stability = f.choice("stability", {"refuse", "warn"}, "refuse",
                         "an LBM setup known to be unstable or badly inaccurate is refused, or only reported") == "warn"
                    ? lbm::StabilityPolicy::warn
                    : lbm::StabilityPolicy::refuse;
  s.expected_velocity = f.quantity("expected_velocity", dim::velocity, 0.0, Range::non_negative(),
                                   "largest expected fluid speed for the stability report (0: the Bernoulli "
                                   "bound sqrt(2 dp / rho), pessimistic for porous flow)");
  s.check_every = f.integer("check_every", 50, Range::closed(1, 1e6), "LBM steps between watchdog scans");
  for (ConfigNode b : f.list("boundaries", "fluid boundaries; faces not named are periodic"))
    s.boundaries.push_back(read_boundary(b, wall_names));
  for (std::size_t i = 0; i < s.boundaries.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (s.boundaries[i].name == s.boundaries[j].name)
        throw InputError(f.where("boundaries") + ": the boundary name '" + s.boundaries[i].name + "' is used twice");
  if (auto fc = f.optional_child("fracture", "fracture-area measurement (seed paper, after Gago & King)");
      fc && f.has("fracture"))
    s.fracture = read_fracture(*fc, s.lo, s.hi);
  f.finish();
  return s;
}

FluidStageSpec read_fluid_stage(ConfigNode& stage, const std::optional<FluidSpec>& fluid) {
  FluidStageSpec s;
  s.on = stage.boolean("fluid", false, "run this stage coupled to the fluid (needs the fluid section)");
  if (s.on && !fluid) stage.fail("fluid", "a fluid stage needs a 'fluid:' section in the case");
  std::vector<std::string> names;
  if (fluid)
    for (const auto& b : fluid->boundaries)
      if (b.kind == lbm::BoundaryKind::pressure) names.push_back(b.name);
  for (ConfigNode p : stage.optional_list("pressures", "pressure boundaries set at the start of a fluid stage")) {
    PressureControl c;
    c.boundary = p.choice("boundary", names, "name of a pressure boundary of the fluid section");
    p.document("boundary", "one of: names of the pressure boundaries");
    c.pressure = p.quantity("value", dim::pressure, kGaugeRange, "gauge pressure");
    c.ramp_time = p.quantity("ramp_time", dim::time, 0.0, Range::non_negative(),
                             "ramp linearly from the boundary's current pressure over this time");
    p.finish();
    s.pressures.push_back(c);
  }
  if (!s.pressures.empty() && !s.on) stage.fail("pressures", "pressures apply to fluid stages only");
  s.freeze_grains = stage.boolean("freeze_grains", false, "fluid stage: grains held still (fluid forces still "
                                                          "summed and recorded)");
  s.slice_every = stage.quantity("slice_every", dim::time, 0.0, Range::non_negative(),
                                 "fluid stage: simulated time between fracture measurements and slice images "
                                 "(0: at every CSV row)");
  return s;
}

}  // namespace softsand::app
