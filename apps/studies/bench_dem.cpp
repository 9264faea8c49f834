#include "apps/studies/bench_dem.hpp"

#include "core/error.hpp"
#include "dem/insertion.hpp"
#include "dem/measure.hpp"
#include "dem/particle_io.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <sstream>

namespace softsand::dem {

namespace {

MaterialTable bench_materials(Real cohesion, Real friction = 0.7) {
  Material m;  // defaults are the paper's material
  m.friction = friction;
  MaterialTable t({m});
  t.set_cohesion_all(cohesion);
  return t;
}

DemSystem make_system(Real side, const MaterialTable& mt, const DemBenchOptions& opt) {
  Domain d;
  d.lo = Vec3::Zero();
  d.hi = Vec3::Constant(side);
  d.periodic = {true, true, true};
  DemSettings st;
  st.dt = opt.dt;
  st.skin = opt.skin;
  st.gravity = false;
  return DemSystem(d, mt, st);
}

}  // namespace

std::string DemBenchScene::describe() const {
  std::ostringstream s;
  s.precision(4);
  s << system.particles().size() << " spheres, periodic cube " << system.domain().length().x()
    << " m, packing fraction " << packing_fraction << ", mean coordination " << coordination << " (non-rattlers "
    << coordination_non_rattlers << "), pressure Sigma/3 = " << pressure << " Pa, built in " << build_seconds << " s";
  return s.str();
}

namespace {
void measure_scene(DemBenchScene& scene) {
  const Region box = Region::box(scene.system.domain().lo, scene.system.domain().hi);
  scene.packing_fraction = packing_fraction(scene.system, box);
  const CoordinationStats cs = mean_coordination(scene.system);
  scene.coordination = cs.mean_all;
  scene.coordination_non_rattlers = cs.mean_non_rattlers;
  scene.pressure = mean_stress_trace(scene.system) / 3.0;
}
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

DemBenchScene build_dem_bench_scene(const DemBenchOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!opt.cache_file.empty() && std::filesystem::exists(opt.cache_file)) {
    const LiggghtsData d = read_liggghts_data(opt.cache_file);
    DemSystem sys = make_system(d.hi.x() - d.lo.x(), bench_materials(opt.cohesion), opt);
    add_particles(sys, d.atoms);
    DemBenchScene scene{sys};
    scene.system.setup();
    measure_scene(scene);
    scene.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return scene;
  }
  if (opt.particles < 10) throw InputError("dem bench: needs at least 10 particles");
  const SizeDistribution dist = SizeDistribution::paper();
  const std::size_t n = static_cast<std::size_t>(opt.particles);
  std::vector<Real> diam(n);
  Real solid = 0;
  for (std::size_t k = 0; k < n; ++k) {
    diam[k] = draw_diameter(dist, opt.seed, k);
    solid += std::numbers::pi / 6 * std::pow(diam[k], 3);
  }
  const Real side = std::cbrt(solid / opt.packing_fraction);
  const Real phi0 = 0.28;
  const Real s0 = std::cbrt(phi0 / opt.packing_fraction);

  // Insert at scaled sizes, without cohesion.
  DemSystem sys = make_system(side, bench_materials(0.0, opt.growth_friction), opt);
  InsertionSpec ins;
  ins.region = Region::box(Vec3::Zero(), Vec3::Constant(side));
  ins.count = opt.particles;
  ins.size = dist;
  ins.size.mean *= s0;
  ins.size.sd *= s0;
  ins.size.min *= s0;
  ins.size.max *= s0;
  ins.seed = opt.seed;
  insert_particles(sys, ins);
  // Target (true) radius of each particle by id: its inserted radius / s0.
  std::vector<Real> target(n);
  {
    const ParticleStore& p = sys.particles();
    for (std::size_t i = 0; i < n; ++i) target[static_cast<std::size_t>(p.id[i])] = p.radius[i] / s0;
  }
  // Grow radii in chunks (each chunk requests a neighbour rebuild).
  const Index chunk = 25;
  const Index nchunks = std::max<Index>(1, opt.growth_steps / chunk);
  for (Index c = 1; c <= nchunks; ++c) {
    const Real s = s0 + (1.0 - s0) * static_cast<Real>(c) / static_cast<Real>(nchunks);
    ParticleStore& p = sys.particles_mut();
    for (std::size_t i = 0; i < p.size(); ++i) p.set_radius(i, (c == nchunks ? 1.0 : s) * target[static_cast<std::size_t>(p.id[i])]);
    sys.run(chunk);
    if (opt.verbose && c % 80 == 0) {
      const CoordinationStats cs = mean_coordination(sys);
      Real dmax = 0;
      for (const PairList::Rec& r : sys.pairs().rec) dmax = std::max(dmax, r.dn);
      std::printf("growth %lld/%lld: z = %.3f, max overlap %.3g m, Sigma/3 = %.4g Pa, KE = %.3g J\n",
                  static_cast<long long>(c), static_cast<long long>(nchunks), cs.mean_all, dmax,
                  mean_stress_trace(sys) / 3, kinetic_energy(sys).total());
    }
  }
  // Relax with cohesion.
  sys.set_materials(bench_materials(opt.cohesion));
  for (Index k = 0; k < opt.relax_steps; k += 500) {
    sys.run(std::min<Index>(500, opt.relax_steps - k));
    if (opt.verbose) {
      const CoordinationStats cs = mean_coordination(sys);
      std::printf("relax %lld: z = %.3f (non-rattlers %.3f), Sigma/3 = %.4g Pa, KE = %.3g J\n",
                  static_cast<long long>(k + 500), cs.mean_all, cs.mean_non_rattlers, mean_stress_trace(sys) / 3,
                  kinetic_energy(sys).total());
    }
  }

  DemBenchScene scene{sys};
  measure_scene(scene);
  if (!opt.cache_file.empty()) write_dem_bench_data(scene, opt.cache_file);
  scene.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return scene;
}

DemBenchScene tile_dem_bench_scene(const DemBenchScene& base, Index particles, const DemBenchOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const ParticleStore& p = base.system.particles();
  const Index nb = static_cast<Index>(p.size());
  if (nb == 0) throw InputError("dem bench: the base scene is empty");
  const Index copies = std::max<Index>(1, std::llround(static_cast<double>(particles) / static_cast<double>(nb)));
  // The most even split of `copies` into three factors (largest first).
  std::array<Index, 3> f{copies, 1, 1};
  for (Index a = 1; a * a * a <= copies; ++a) {
    if (copies % a) continue;
    for (Index b = a; a * b * b <= copies; ++b) {
      if ((copies / a) % b) continue;
      const Index c = copies / a / b;
      if (c - a < f[0] - f[2]) f = {c, b, a};
    }
  }
  const Real side = base.system.domain().length().x();
  Domain d;
  d.lo = Vec3::Zero();
  d.hi = Vec3(f[0] * side, f[1] * side, f[2] * side);
  d.periodic = {true, true, true};
  DemSettings st;
  st.dt = opt.dt;
  st.skin = opt.skin;
  st.gravity = false;
  DemSystem sys(d, base.system.materials(), st);
  sys.particles_mut().reserve(static_cast<std::size_t>(copies * nb));
  Index copy = 0;
  for (Index cz = 0; cz < f[2]; ++cz)
    for (Index cy = 0; cy < f[1]; ++cy)
      for (Index cx = 0; cx < f[0]; ++cx, ++copy) {
        const Vec3 shift = side * Vec3(static_cast<Real>(cx), static_cast<Real>(cy), static_cast<Real>(cz));
        for (std::size_t i = 0; i < p.size(); ++i)
          sys.add_particle(p.id[i] + copy * nb, p.type[i], p.x[i] - base.system.domain().lo + shift, p.radius[i], p.v[i],
                           p.omega[i]);
      }
  DemBenchScene scene{sys};
  scene.system.setup();
  measure_scene(scene);
  scene.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return scene;
}

void write_dem_bench_data(const DemBenchScene& scene, const std::string& path) {
  write_liggghts_data(path, scene.system, "softsand bench dem");
}

std::uint64_t particle_state_hash(const DemSystem& sys) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const std::vector<Vec3>& a) {
    const auto* b = reinterpret_cast<const unsigned char*>(a.data());
    for (std::size_t k = 0; k < a.size() * sizeof(Vec3); ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  const ParticleStore& p = sys.particles();
  for (const auto* a : {&p.x, &p.v, &p.omega, &p.f, &p.torque}) mix(*a);
  return h;
}

DemBenchResult run_dem_bench(const DemBenchScene& scene, int threads, const DemBenchOptions& opt) {
  if (threads < 1) throw InputError("dem bench: threads must be >= 1");
  DemBenchResult r;
  r.threads = threads;
  DemSystem sys = scene.system;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    sys.run(opt.warmup_steps);
    const Index rb0 = sys.rebuild_count();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    sys.run(opt.timed_steps);
    r.cpu_seconds = cpu_now() - c0;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.rebuilds = sys.rebuild_count() - rb0;
  });
  r.particles = static_cast<Index>(sys.particles().size());
  r.steps = opt.timed_steps;
  r.particle_steps_per_s = static_cast<Real>(r.particles) * static_cast<Real>(r.steps) / r.seconds;
  r.particle_steps_per_cpu_s = static_cast<Real>(r.particles) * static_cast<Real>(r.steps) / r.cpu_seconds;
  r.bytes_per_particle = static_cast<Real>(sys.bytes()) / static_cast<Real>(r.particles);
  r.state_hash = particle_state_hash(sys);
  return r;
}

}  // namespace softsand::dem
