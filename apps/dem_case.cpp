#include "apps/dem_case.hpp"

#include "apps/text_format.hpp"
#include "core/error.hpp"
#include "dem/particle_io.hpp"

#include <algorithm>
#include <cmath>

namespace softsand::app {
namespace {

Vec3 vec(const std::vector<double>& v) { return Vec3(v[0], v[1], v[2]); }

std::string join_names(const std::vector<std::string>& names) {
  std::string j;
  for (const std::string& n : names) j.append(j.empty() ? "" : ", ").append(n);
  return j.empty() ? "none" : j;
}

}  // namespace

int read_axis(ConfigNode& n, std::string_view key, std::string_view def) {
  const std::string a = n.choice(key, {"x", "y", "z"}, def, "axis of the shape");
  return a == "x" ? 0 : a == "y" ? 1 : 2;
}

std::string_view stage_end_name(StageEnd kind) {
  switch (kind) {
    case StageEnd::quiescent: return "static";
    case StageEnd::time: return "time";
    case StageEnd::strain: return "strain";
  }
  return "?";
}

namespace {

RegionSpec read_region_shape(ConfigNode r) {
  RegionSpec s;
  const std::string shape = r.which_of({"box", "cylinder", "octagon"}, "region shape");
  s.kind = shape == "box" ? RegionSpec::Kind::box
           : shape == "cylinder" ? RegionSpec::Kind::cylinder
                                 : RegionSpec::Kind::octagonal_prism;
  ConfigNode g = r.child(shape, "region geometry");
  if (s.kind == RegionSpec::Kind::box) {
    s.lo = vec(g.quantity_vector("lo", 3, dim::length, "lower corner of the box"));
    s.hi = vec(g.quantity_vector("hi", 3, dim::length, "upper corner of the box"));
    for (int a = 0; a < 3; ++a)
      if (!(s.hi[a] > s.lo[a])) g.fail("hi", "every coordinate of hi must exceed lo");
  } else {
    s.centre = vec(g.quantity_vector("centre", 3, dim::length, {0, 0, 0}, "a point on the axis"));
    s.axis = read_axis(g, "axis", "z");
    const bool cylinder = s.kind == RegionSpec::Kind::cylinder;
    s.radius = g.quantity(cylinder ? "radius" : "inradius", dim::length, Range::positive(),
                          cylinder ? "cylinder radius" : "centre-to-face distance of the octagon");
    s.from = g.quantity("from", dim::length, Range::any(), "start of the shape along its axis");
    s.to = g.quantity("to", dim::length, Range::any(), "end of the shape along its axis");
    if (!(s.to > s.from)) g.fail("to", "'to' must exceed 'from'");
  }
  g.finish();
  r.finish();
  return s;
}

}  // namespace

RegionSpec read_region(ConfigNode& parent, std::string_view key, std::string_view doc) {
  return read_region_shape(parent.child(key, doc));
}

std::optional<RegionSpec> read_optional_region(ConfigNode& parent, std::string_view key, std::string_view doc) {
  std::optional<ConfigNode> r = parent.optional_child(key, doc);
  if (!r || !parent.has(key)) return std::nullopt;
  return read_region_shape(*r);
}

namespace {

// 0.1 um to 1 m: the time step scales with the radius; a 1e-300 m grain never finishes a stage.
const Range kDiameterRange = Range::closed(1e-7, 1.0);

DiameterSpec read_diameter(ConfigNode n) {
  DiameterSpec d;
  d.distribution = n.choice("distribution", {"truncated_normal", "uniform", "fixed"}, "truncated_normal",
                            "grain diameter distribution");
  if (d.distribution == "fixed") {
    d.value = n.quantity("value", dim::length, kDiameterRange, "the diameter of every grain");
    d.min = d.max = d.mean = d.value;
  } else {
    d.min = n.quantity("min", dim::length, kDiameterRange, "smallest diameter");
    d.max = n.quantity("max", dim::length, kDiameterRange, "largest diameter");
    if (!(d.max >= d.min)) n.fail("max", "max must be at least min");
    if (d.distribution == "truncated_normal") {
      d.mean = n.quantity("mean", dim::length, Range::positive(), "mean of the untruncated normal");
      d.sd = n.quantity("sd", dim::length, Range::positive(), "standard deviation of the untruncated normal");
    } else {
      d.mean = 0.5 * (d.min + d.max);
    }
  }
  n.finish();
  return d;
}

dem::Material read_material(ConfigNode m) {
  dem::Material out;
  // Bounded so that the time step (which scales with sqrt(density / Y) and the radius) stays
  // one a run can take: Y = 1e300 Pa passed and then never finished a 1 ms stage.
  out.density = m.quantity("density", dim::density, 2650.0, Range::closed(1.0, 1e5),
                           "grain density (quartz: 2650 kg/m^3)");
  out.young = m.quantity("young", dim::pressure, Range::closed(1e3, 1e13), "Young's modulus Y (diamond: 1.2e12 Pa)");
  out.poisson = m.number("poisson", Range::open(-1.0, 0.5), "Poisson ratio");
  out.friction = m.number("friction", Range::non_negative(), "Coulomb friction coefficient mu");
  out.restitution = m.number("restitution", Range::closed(1e-6, 1.0), "normal coefficient of restitution e");
  out.rolling_friction = m.number("rolling_friction", 0.0, Range::closed(0.0, 10.0),
                                  "rolling friction coefficient mu_r (contact.rolling: cdt; torque mu_r R* |Fn|)");
  m.finish();
  return out;
}

// One slot of the contact law: a word from the slot's table in dem/contact_law.hpp.
template <class List>
std::uint8_t read_slot(ConfigNode& k, std::string_view key, std::string_view def, std::string_view doc) {
  std::vector<std::string> names;
  for (std::string_view n : dem::slot_names(List{})) names.emplace_back(n);
  return *dem::slot_index(List{}, k.choice(key, names, def, doc));
}

void read_contact(ConfigNode& root, DemCase& c) {
  std::optional<ConfigNode> section = root.optional_child(
      "contact", "the contact law as one model per slot (defaults: LIGGGHTS' hertz tangential history cohesion sjkr)");
  if (!section) return;  // every slot at its default
  ConfigNode& k = *section;
  c.contact.normal = read_slot<dem::NormalSlots>(
      k, "normal", "hertz",
      "normal force: hertz (Hertz with LIGGGHTS' damping) or linear (spring-dashpot; kn = the Hertz secant "
      "stiffness at linear_overlap, damping from the restitution)");
  c.contact.tangential = read_slot<dem::TangentialSlots>(
      k, "tangential", "history", "tangential force: history (Mindlin spring with Coulomb limit, LIGGGHTS)");
  c.contact.cohesion = read_slot<dem::CohesionSlots>(
      k, "cohesion", "sjkr", "cohesion: sjkr (Ch times the contact area, set by the stages) or none");
  c.contact.rolling = read_slot<dem::RollingSlots>(
      k, "rolling", "none",
      "rolling resistance: none or cdt (constant torque mu_r R* |Fn| against the rolling; mu_r per material)");
  c.linear_reference_overlap =
      k.number("linear_overlap", 0.01, Range::open(0.0, 1.0),
               "normal: linear only: the overlap / R* at which its stiffness equals the Hertz secant stiffness");
  k.finish();
}


WallSpec read_wall(ConfigNode w, std::size_t ntypes) {
  WallSpec s;
  s.name = w.text("name", "name used by stages to move or remove the wall");
  const std::string shape = w.which_of(wall_shape_names(), "wall shape");
  for (const WallShapeKind& k : wall_shapes())
    if (k.name == shape) s.shape = &k;
  s.material_type = static_cast<int>(
      w.index("material", 0, ntypes, "materials", "material type of the wall (index into materials)"));
  s.fluid_transparent = w.boolean("fluid_transparent", false, "lets fluid through (screens), grains not");
  ConfigNode g = w.child(shape, "wall geometry");
  s.shape->read(g, s);
  g.finish();
  w.finish();
  return s;
}

WallControl read_control(ConfigNode c, const std::vector<std::string>& wall_names) {
  WallControl w;
  w.wall = c.choice("wall", wall_names, "name of the wall (from the walls section)");
  c.document("wall", "one of: names of walls");
  const std::string motion = c.which_of({"fixed", "velocity", "servo"}, "motion law");
  w.motion = motion == "velocity" ? dem::WallMotion::velocity
             : motion == "servo"  ? dem::WallMotion::servo
                                  : dem::WallMotion::fixed;
  if (w.motion == dem::WallMotion::velocity) {
    w.velocity = vec(c.quantity_vector("velocity", 3, dim::velocity, "constant wall velocity"));
  } else if (w.motion == dem::WallMotion::servo) {
    ConfigNode s = c.child("servo", "force-controlled wall");
    w.force = s.quantity("force", dim::force, Range::non_negative(),
                         "compressive force to hold (per wall: each piston of an octagon pushes with it)");
    w.max_speed = s.quantity("max_speed", dim::velocity, 0.05, Range::positive(), "speed limit of the wall");
    w.gain = s.quantity("gain", dim::velocity / dim::force, 0.0, Range::non_negative(),
                        "speed per unit force error; 0: max_speed / force. Either is capped at the stability limit of the wall's contacts, 1 / (2 (dashpot + stiffness dt)) summed over them");
    w.ramp_time = s.quantity("ramp_time", dim::time, 0.0, Range::non_negative(),
                             "ramp the target force linearly from the wall's current load over this time");
    s.finish();
  } else {
    c.boolean("fixed", true, "hold the wall where it is");
  }
  c.finish();
  return w;
}

UntilSpec read_until(ConfigNode u) {
  UntilSpec s;
  const std::string kind = u.which_of({"static", "time", "strain"}, "end condition of the stage");
  s.kind = kind == "time" ? StageEnd::time : kind == "strain" ? StageEnd::strain : StageEnd::quiescent;
  if (s.kind == StageEnd::time) {
    s.time = u.quantity("time", dim::time, Range{0.0, 1e4, true, false}, "simulated duration of the stage");
  } else if (s.kind == StageEnd::strain) {
    s.strain = u.number("strain", Range::positive(), "axial strain at which the stage ends");
    if (auto pp = u.optional_child("post_peak", "strain: also end once the stress has fallen this far after the peak")) {
      UntilSpec::PostPeak q;
      q.drop = pp->number("drop", 0.4, Range::open(0, 1),
                          "end when the axial stress is below (1 - drop) of the peak stress ...");
      q.after_strain = pp->number("after_strain", 0.01, Range::non_negative(),
                                  "... and the strain is at least this far past the strain at the peak");
      pp->finish();
      s.post_peak = q;
    }
  } else {
    ConfigNode st = u.child("static", "quiescence: kinetic energy low and servo walls on target");
    s.ke_per_particle = st.quantity("kinetic_energy_per_grain", dim::energy, 1e-12, Range::positive(),
                                    "mean kinetic energy per grain below which the packing is static (energy of grains in contact with a grain or wall; free-flying grains are counted in the summary, not here)");
    s.force_tolerance = st.number("force_tolerance", 0.02, Range::positive(),
                                  "servo walls must hold their target within this relative error");
    s.min_time = st.quantity("min_time", dim::time, 0.01, Range::non_negative(),
                             "the stage runs at least this long before it may be declared static (lets the "
                             "pack respond to new cohesion or wall laws)");
    st.finish();
  }
  s.max_time = u.quantity("max_time", dim::time, 10.0, Range{0.0, 1e4, true, false},
                          "a stage that has not ended after this simulated time stops with an error");
  u.finish();
  return s;
}

StageSpec read_stage(ConfigNode s, const std::vector<WallSpec>& walls, const std::optional<FluidSpec>& fluid) {
  StageSpec st;
  st.name = s.name("name", "stage name (output files and summary keys)");
  st.cohesion_pp = s.optional_quantity("cohesion", dim::pressure, Range::non_negative(),
                                       "grain-grain cohesion energy density Ch (SJKR); unchanged when absent");
  st.cohesion_pw = s.optional_quantity("wall_cohesion", dim::pressure, Range::non_negative(),
                                       "grain-wall cohesion energy density; unchanged when absent");
  std::vector<std::string> names;
  for (const WallSpec& w : walls) names.push_back(w.name);
  for (ConfigNode wc : s.optional_list("walls", "motion laws of walls during the stage (others keep theirs)"))
    st.walls.push_back(read_control(wc, names));
  st.remove_walls = s.choice_list("remove_walls", names, "walls removed at the start of the stage");
  s.document("remove_walls", "list of: names of walls");
  st.strain_wall = s.text("strain_wall", "", "wall whose displacement defines the axial strain (stage 'strain')");
  if (!st.strain_wall.empty() && std::find(names.begin(), names.end(), st.strain_wall) == names.end())
    s.fail("strain_wall", "'" + st.strain_wall + "' is not a wall of the case (walls: " + join_names(names) + ")");
  st.keep_inside = read_optional_region(s, "keep_inside", "delete grains outside this region (at the start of the stage)");
  st.until = read_until(s.child("until", "end condition"));
  st.output_every = s.quantity("vtk_every", dim::time, 0.0, Range::non_negative(),
                               "simulated time between VTK snapshots (0: only at the end of the stage)");
  st.record_every = s.quantity("record_every", dim::time, 0.0, Range::non_negative(),
                               "simulated time between rows of the stage's CSV time series (0: 200 rows)");
  st.checkpoint = s.boolean("checkpoint", true, "write an HDF5 checkpoint at the end of the stage");
  st.fluid = read_fluid_stage(s, fluid);
  if (st.fluid.on && st.until.kind != StageEnd::time)
    s.fail("until", "a fluid stage ends after a time (until: {time: ...}), not on '" +
                        std::string(stage_end_name(st.until.kind)) + "'");
  s.finish();
  return st;
}

}  // namespace

dem::Region RegionSpec::build() const {
  switch (kind) {
    case Kind::box: return dem::Region::box(lo, hi);
    case Kind::cylinder: return dem::Region::cylinder(centre, axis, radius, from, to);
    case Kind::octagonal_prism: return dem::Region::octagonal_prism(centre, axis, radius, from, to);
  }
  return dem::Region::box(lo, hi);
}

dem::MaterialTable material_table(const DemCase& c) {
  dem::MaterialTable t(c.materials);
  t.set_linear_reference_overlap(c.linear_reference_overlap);
  for (const PairOverride& p : c.pairs) {
    const auto a = static_cast<std::size_t>(p.a), b = static_cast<std::size_t>(p.b);
    if (p.friction) t.set_friction(a, b, *p.friction);
    if (p.restitution) t.set_restitution(a, b, *p.restitution);
    if (p.rolling_friction) t.set_rolling_friction(a, b, *p.rolling_friction);
    if (p.cohesion_scale) t.set_cohesion_scale(a, b, *p.cohesion_scale);
  }
  return t;
}

DemCase load_dem_case(ConfigNode root) {
  DemCase c;
  c.name = root.name("name", "case", "name of the case (the default run folder is runs/<name>)");
  c.seed = static_cast<unsigned long long>(root.integer("seed", 1, Range::non_negative(), "random seed"));
  for (ConfigNode m : root.list("materials", "material types; grains and walls refer to them by index"))
    c.materials.push_back(read_material(m));
  read_contact(root, c);
  for (ConfigNode q : root.optional_list(
           "pairs", "coefficients of pairs of material types in place of the mean of the two materials' values "
                    "(the default mixing rule); grain-grain and grain-wall alike, a wall counting as its material")) {
    PairOverride o;
    const std::vector<double> ab = q.quantity_vector("materials", 2, dim::none, "the two material types (indices)");
    for (double v : ab)
      if (!(v >= 0 && v < static_cast<double>(c.materials.size()) && v == std::floor(v)))
        q.fail("materials", "material types are indices 0 to " + std::to_string(c.materials.size() - 1));
    q.document("materials", "list of 2 numbers", "", "[0, number of materials - 1]");
    o.a = static_cast<int>(ab[0]);
    o.b = static_cast<int>(ab[1]);
    o.friction = q.optional_quantity("friction", dim::none, Range::non_negative(), "Coulomb friction of the pair");
    o.restitution = q.optional_quantity("restitution", dim::none, Range::closed(1e-6, 1.0), "restitution of the pair");
    o.rolling_friction = q.optional_quantity("rolling_friction", dim::none, Range::closed(0.0, 10.0),
                                             "rolling friction of the pair (contact.rolling: cdt)");
    o.cohesion_scale = q.optional_quantity("cohesion_scale", dim::none, Range::non_negative(),
                                           "factor on the stages' grain-grain cohesion for this pair (1: the stage's Ch)");
    q.finish();
    for (const PairOverride& e : c.pairs)
      if ((e.a == o.a && e.b == o.b) || (e.a == o.b && e.b == o.a))
        q.fail("materials", "the pair (" + std::to_string(o.a) + ", " + std::to_string(o.b) + ") is given twice");
    c.pairs.push_back(o);
  }

  ConfigNode d = root.child("domain", "simulation box");
  c.domain_lo = vec(d.quantity_vector("lo", 3, dim::length, "lower corner"));
  c.domain_hi = vec(d.quantity_vector("hi", 3, dim::length, "upper corner"));
  for (int a = 0; a < 3; ++a)
    if (!(c.domain_hi[a] > c.domain_lo[a])) d.fail("hi", "every coordinate of hi must exceed lo");
  {
    ConfigNode p = d.child("periodic", "periodic axes");
    c.periodic = {p.boolean("x", false, "periodic along x"), p.boolean("y", false, "periodic along y"),
                  p.boolean("z", false, "periodic along z")};
    p.finish();
  }
  d.finish();

  ConfigNode p = root.child("particles", "initial grains: inserted at random or read from a file");
  const std::string src = p.which_of({"insert", "file"}, "source of grains");
  if (src == "insert") {
    ConfigNode ins = p.child("insert", "random loose insertion without overlap");
    InsertSpec is;
    is.count = ins.integer("count", Range::closed(1, 5e7), "number of grains");
    is.type = static_cast<int>(
        ins.index("material", 0, c.materials.size(), "materials", "material type of the grains"));
    is.region = read_region(ins, "region", "where the grains are inserted");
    is.exclude = read_optional_region(ins, "exclude", "grains must not touch this region (e.g. an inlet)");
    is.diameter = read_diameter(ins.child("diameter", "grain diameters"));
    ins.finish();
    c.particles.insert = is;
  } else {
    c.particles.file = p.input_file(
        "file", dem::kMaxParticleFileBytes,
        "grains from a file, relative to the case file's folder: a name ending in .csv is CSV with the header "
        "id,type,x,y,z,radius[,vx,vy,vz] (SI units, 0-based material types, '#' comment lines); any other name "
        "is a LIGGGHTS data file (atom_style granular: id type diameter density x y z [ix iy iz], 1-based ids "
        "and types, optional Velocities section); at most 4 GiB");
  }
  p.finish();

  for (ConfigNode w : root.optional_list("walls", "walls: planes, rectangles, cylinders, octagons of 8 pistons"))
    c.walls.push_back(read_wall(w, c.materials.size()));
  for (std::size_t i = 0; i < c.walls.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.walls[i].name == c.walls[j].name) throw InputError("walls: the name '" + c.walls[i].name + "' is used twice");

  ConfigNode t = root.child("time", "time stepping");
  c.time.mode = t.choice("mode", {"auto", "fixed", "adaptive"}, "auto",
                         "auto: one step for the whole run from the stability limit of an assumed dense packing; "
                         "fixed: dt; adaptive: starts at the auto step, then every adapt_every steps safety x the "
                         "stability limit of the current contacts (their stiffness at their overlap, coordination, "
                         "damping), growing by at most max_growth per update, at most the Hertz contact time at "
                         "impact_speed / 20");
  c.time.dt = t.quantity("dt", dim::time, 0.0, Range::closed(0.0, 1.0),
                         "the time step when mode is fixed (from 1e-12 s; unused in modes auto and adaptive)");
  if (c.time.mode == "fixed" && !(c.time.dt >= 1e-12))
    t.fail("dt", "a fixed time step must be in [1e-12, 1] s (got " + fmt("%g", c.time.dt) +
                     " s; a smaller step would need more steps than any run can take)");
  c.time.policy = t.choice("policy", {"refuse", "warn"}, "refuse",
                           "a fixed dt above the estimated stability limit: refuse (exit 2) or warn and run it "
                           "(for a step measured stable on the scene; the watchdog stays on)");
  c.time.safety = t.number("safety", 1.0, Range::closed(0.01, 1.0), "factor applied to the automatic time step");
  c.time.skin = t.quantity("skin", dim::length, 2e-4, Range::positive(), "Verlet skin of the neighbour lists");
  c.time.gravity = t.boolean("gravity", false, "gravity along -z (the paper runs without)");
  c.time.impact_speed = t.quantity("impact_speed", dim::velocity, 0.5, Range::closed(1e-6, 1e3),
                                   "largest expected impact speed (for the Hertz contact time)");
  c.time.expected_overlap =
      t.number("expected_overlap", 0.0, Range::closed(0.0, 0.5),
               "typical overlap / mean radius assumed by the automatic time step (0: from the largest cohesion "
               "of the stages; deeper overlaps mean stiffer contacts and a smaller stable step)");
  c.time.adapt_every = t.integer("adapt_every", 50, Range::closed(1, 100000),
                                 "adaptive mode: steps between updates of the time step");
  c.time.max_growth = t.number("max_growth", 1.1, Range::closed(1.0, 2.0),
                               "adaptive mode: largest factor by which the time step may grow at one update (a "
                               "falling limit is followed at once)");
  c.time.max_overlap_ratio =
      t.number("max_overlap_ratio", dem::kDefaultMaxOverlapRatio, Range::open(0.0, 1.0),
               "watchdog: an overlap above this fraction of the smaller radius stops the run (soft grains "
               "such as the paper's Y = 1e7 Pa reach 10-20% physically at 100 kPa)");
  c.time.watchdog_every =
      t.integer("watchdog_every", 20, Range::closed(1, 1000),
                "steps between full watchdog checks (non-finite values, runaway motion); runaway overlaps are "
                "flagged by the force loops at every step");
  t.finish();

  std::vector<std::string> wall_names;
  for (const WallSpec& w : c.walls) wall_names.push_back(w.name);
  c.fluid = load_fluid_spec(root, c.domain_lo, c.domain_hi, wall_names);
  dem::MaterialTable stage_materials = material_table(c);
  for (ConfigNode s : root.list("stages", "the protocol, run in order")) {
    c.stages.push_back(read_stage(s, c.walls, c.fluid));
    const StageSpec& st = c.stages.back();
    const char* coh_key = st.cohesion_pp.value_or(0) > 0 ? "cohesion" : "wall_cohesion";
    if (c.contact.cohesion == 0 && (st.cohesion_pp.value_or(0) > 0 || st.cohesion_pw.value_or(0) > 0))
      s.fail(coh_key, "a cohesion above 0 needs a cohesion law (contact: {cohesion: sjkr}); the case has "
                      "contact.cohesion: none");
    // The cohesion the stage sets must be one the normal law balances (as the run will check).
    if (st.cohesion_pp) stage_materials.set_cohesion_all(*st.cohesion_pp);
    if (st.cohesion_pw)
      for (std::size_t i = 0; i < stage_materials.num_types(); ++i)
        for (std::size_t j = 0; j < stage_materials.num_types(); ++j) stage_materials.set_wall_cohesion(i, j, *st.cohesion_pw);
    try {
      dem::check_cohesion_balance(c.contact, stage_materials);
    } catch (const InputError& e) {
      s.fail(coh_key, e.what());
    }
    for (std::size_t j = 0; j + 1 < c.stages.size(); ++j)
      if (c.stages[j].name == c.stages.back().name)
        s.fail("name", "the stage name '" + c.stages.back().name + "' is used twice (stages[" + std::to_string(j) +
                           "] has it); each stage writes files under its name");
  }
  // The top level too: a misspelt `sed: 1` must not pass for the default seed.
  root.finish();
  return c;
}

}  // namespace softsand::app
