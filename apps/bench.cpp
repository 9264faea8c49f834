#include "apps/bench.hpp"

#include "apps/peak_memory.hpp"
#include "apps/text_format.hpp"

#include "core/error.hpp"
#include "apps/studies/bench_coupled.hpp"
#include "apps/studies/bench_dem.hpp"
#include "apps/studies/bench_lbm.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace softsand::app {

namespace fs = std::filesystem;

namespace {

// Runs a shell command and returns the value of `key=<number>` from its stdout, if any.
std::optional<double> run_and_read(const std::string& command, const std::string& key) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return std::nullopt;
  std::array<char, 512> buf{};
  std::optional<double> value;
  while (std::fgets(buf.data(), buf.size(), pipe.get())) {
    const std::string line(buf.data());
    if (line.rfind(key + "=", 0) == 0) value = std::strtod(line.c_str() + key.size() + 1, nullptr);
  }
  return value;
}

bool have_command(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// "5e5", "1.6e5": the grain count in the key of the sized figure.
std::string count_tag(double n) {
  const int e = static_cast<int>(std::floor(std::log10(n)));
  return fmt("%g", n / std::pow(10.0, e)) + "e" + std::to_string(e);
}

int bench_dem(const Options& o) {
  dem::DemBenchOptions opt;
  // The packing takes a minute or two to build; it is kept between invocations.
  opt.cache_file = (fs::temp_directory_path() / "softsand_bench_dem_20k.data").string();
  if (!o.json) std::fprintf(stderr, "building the dense cohesive packing (%lld spheres)...\n", (long long)opt.particles);
  const dem::DemBenchScene base = dem::build_dem_bench_scene(opt);
  if (!o.json) std::fprintf(stderr, "%s\n", base.describe().c_str());
  // --particles N: the packing tiled to ~N grains; the steps scaled so that a timed run does
  // the same particle-steps as the default (2000 x 20,000), with at least 50 of each.
  const bool sized = o.particles > 0;
  const dem::DemBenchScene scene =
      sized ? dem::tile_dem_bench_scene(base, static_cast<Index>(std::llround(o.particles)), opt) : base;
  if (sized) {
    const double scale = static_cast<double>(opt.particles) / static_cast<double>(scene.system.particles().size());
    opt.warmup_steps = std::max<Index>(50, std::llround(static_cast<double>(opt.warmup_steps) * scale));
    opt.timed_steps = std::max<Index>(50, std::llround(static_cast<double>(opt.timed_steps) * scale));
    if (!o.json) std::fprintf(stderr, "tiled: %s\n", scene.describe().c_str());
  }
  const dem::DemBenchResult r1 = dem::run_dem_bench(scene, 1, opt);
  const dem::DemBenchResult r2 = dem::run_dem_bench(scene, 2, opt);
  nlohmann::json j;
  j["particles"] = r1.particles;
  j["packing_fraction"] = scene.packing_fraction;
  j["coordination"] = scene.coordination;
  j["pressure_pa"] = scene.pressure;
  j["timed_steps"] = r1.steps;
  j["particle_steps_per_s_1t"] = r1.particle_steps_per_s;
  j["particle_steps_per_s_2t"] = r2.particle_steps_per_s;
  j["speedup_2t"] = r2.particle_steps_per_s / r1.particle_steps_per_s;
  j["bytes_per_particle"] = r1.bytes_per_particle;
  if (sized) {
    const std::string tag = count_tag(static_cast<double>(r1.particles));
    j["particle_steps_per_s_1t_" + tag] = r1.particle_steps_per_s;
    j["particle_steps_per_s_2t_" + tag] = r2.particle_steps_per_s;
    j["particle_steps_per_cpu_s_1t"] = r1.particle_steps_per_cpu_s;
    j["warmup_steps"] = opt.warmup_steps;
    // Upper bound: the base packing, the tiled scene and the timed copy are all alive.
    j["peak_rss_mib"] = peak_rss_mib();
  }

  const fs::path script = fs::path(SOFTSAND_SOURCE_DIR) / "bench" / "liggghts" / "run_bench.sh";
  if (have_command("liggghts") && fs::exists(script)) {
    const fs::path data = fs::temp_directory_path() / "softsand_bench_dem.data";
    dem::write_dem_bench_data(scene, data.string());
    for (int ranks : {1, 2}) {
      const std::string cmd = "bash '" + script.string() + "' '" + data.string() + "' " + std::to_string(ranks) + " " +
                              std::to_string(opt.warmup_steps) + " " + std::to_string(opt.timed_steps);
      if (auto v = run_and_read(cmd, "particle_steps_per_s")) {
        j["liggghts_particle_steps_per_s_" + std::to_string(ranks) + "r"] = *v;
      }
    }
    if (j.contains("liggghts_particle_steps_per_s_1r"))
      j["ratio_vs_liggghts_1t"] = r1.particle_steps_per_s / j["liggghts_particle_steps_per_s_1r"].get<double>();
    if (j.contains("liggghts_particle_steps_per_s_2r"))
      j["ratio_vs_liggghts_2t"] = r2.particle_steps_per_s / j["liggghts_particle_steps_per_s_2r"].get<double>();
    fs::remove(data);
  } else {
    j["liggghts"] = "not installed (apt-get install -y --no-install-recommends liggghts)";
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("DEM benchmark: %lld spheres, %lld timed steps\n", (long long)r1.particles, (long long)r1.steps);
    std::printf("  softsand  1 thread : %.3g particle-steps/s\n", r1.particle_steps_per_s);
    std::printf("  softsand  2 threads: %.3g particle-steps/s (speed-up %.2f)\n", r2.particle_steps_per_s,
                r2.particle_steps_per_s / r1.particle_steps_per_s);
    std::printf("  memory: %.0f bytes per particle\n", r1.bytes_per_particle);
    if (j.contains("liggghts_particle_steps_per_s_1r"))
      std::printf("  LIGGGHTS 1 rank  : %.3g particle-steps/s (softsand/LIGGGHTS = %.2f)\n",
                  j["liggghts_particle_steps_per_s_1r"].get<double>(), j["ratio_vs_liggghts_1t"].get<double>());
    if (j.contains("liggghts_particle_steps_per_s_2r"))
      std::printf("  LIGGGHTS 2 ranks : %.3g particle-steps/s (softsand/LIGGGHTS = %.2f)\n",
                  j["liggghts_particle_steps_per_s_2r"].get<double>(), j["ratio_vs_liggghts_2t"].get<double>());
  }
  return 0;
}

int bench_lbm(const Options& o) {
  const int n = o.quick ? 64 : 128;
  const lbm::LbmBenchResult r1 = lbm::bench_lbm(1, n);
  const lbm::LbmBenchResult r2 = lbm::bench_lbm(2, n);
  nlohmann::json j;
  j["box"] = n;
  // The kernel (lbm::Solver) streams in place with ordinary stores: 304 B per cell update
  // against the roofline from the triad measured in the same run. The ordinary_stores
  // keys are kept for old scripts: the in-place kernel is the ordinary-store kernel.
  j["bytes_per_cell_update"] = r1.bytes_per_cell;
  j["bytes_per_cell_storage"] = r1.bytes_per_cell_storage;
  j["mlups_1t"] = r1.mlups_trt;
  j["mlups_2t"] = r2.mlups_trt;
  j["mlups_bgk_1t"] = r1.mlups_bgk;
  j["mlups_bgk_2t"] = r2.mlups_bgk;
  j["mlups_trt_1t"] = r1.mlups_trt;
  j["mlups_trt_2t"] = r2.mlups_trt;
  j["mlups_bounded_1t"] = r1.mlups_bounded;
  j["mlups_bounded_2t"] = r2.mlups_bounded;
  j["bounded_over_periodic_1t"] = r1.mlups_bounded / r1.mlups_trt;
  j["bounded_over_periodic_2t"] = r2.mlups_bounded / r2.mlups_trt;
  j["mlups_ordinary_stores_bgk_1t"] = r1.mlups_bgk;
  j["mlups_ordinary_stores_trt_1t"] = r1.mlups_trt;
  j["mlups_ordinary_stores_trt_2t"] = r2.mlups_trt;
  j["mlups_regularized_1t"] = r1.mlups_regularized;
  j["mlups_regularized_2t"] = r2.mlups_regularized;
  j["triad_gbs_stream_convention_1t"] = r1.triad_gbs_stream;
  j["triad_gbs_stream_convention_2t"] = r2.triad_gbs_stream;
  j["roofline_mlups_1t"] = r1.roofline_mlups;
  j["roofline_mlups_2t"] = r2.roofline_mlups;
  j["fraction_of_roofline_1t"] = r1.fraction_trt;
  j["fraction_of_roofline"] = r2.fraction_trt;
  j["fraction_of_roofline_bounded_1t"] = r1.fraction_bounded;
  j["fraction_of_roofline_bounded_2t"] = r2.fraction_bounded;
  // Single-precision storage (fluid.precision: single): TRT on the same periodic box, its
  // roofline from its own bytes per update (152 B) and the same triad.
  j["mlups_single_1t"] = r1.mlups_single;
  j["mlups_single_2t"] = r2.mlups_single;
  j["bytes_per_cell_storage_single"] = r1.bytes_per_cell_storage_single;
  j["bytes_per_cell_update_single"] = r1.bytes_per_cell_single;
  j["roofline_mlups_single_1t"] = r1.roofline_single_mlups;
  j["roofline_mlups_single_2t"] = r2.roofline_single_mlups;
  j["fraction_of_roofline_single_1t"] = r1.fraction_single;
  j["fraction_of_roofline_single_2t"] = r2.fraction_single;
  j["single_over_double_1t"] = r1.mlups_single / r1.mlups_trt;
  j["single_over_double_2t"] = r2.mlups_single / r2.mlups_trt;
  const fs::path script = fs::path(SOFTSAND_SOURCE_DIR) / "bench" / "palabos" / "build_and_run.sh";
  if (fs::exists("/usr/include/palabos") || fs::exists("/usr/include/palabos3D.h")) {
    if (auto v = run_and_read("bash '" + script.string() + "' " + std::to_string(n), "palabos_mlups_1t")) {
      j["palabos_mlups_1t"] = *v;
      j["ratio_vs_palabos_1t"] = r1.mlups_bgk / *v;
    }
  } else {
    j["palabos"] = "not installed (apt-get install -y libplb-dev)";
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s\n%s\n", r1.text().c_str(), r2.text().c_str());
    if (j.contains("palabos_mlups_1t"))
      std::printf("Palabos 1 rank (BGK): %.1f MLUPS; softsand BGK 1 thread / Palabos = %.2f\n",
                  j["palabos_mlups_1t"].get<double>(), j["ratio_vs_palabos_1t"].get<double>());
  }
  return 0;
}

int bench_coupled(const Options& o) {
  coupling::BenchCoupledOptions opt;
  const coupling::BenchCoupledResult r = coupling::bench_coupled(opt);
  nlohmann::json j;
  j["lattice"] = {r.nx, r.ny, r.nz};
  j["particles"] = r.particles;
  j["covered_cells_fraction"] = r.covered_cells_fraction;
  j["threads"] = r.threads;
  j["seconds_per_step"] = {{"solid_fraction", r.t_solid_fraction}, {"solid_velocity", r.t_solid_velocity}, {"lbm_psm", r.t_lbm}, {"forces", r.t_forces},
                           {"dem", r.t_dem}, {"coupled", r.t_coupled}, {"pure_lbm", r.t_pure_lbm}};
  j["coupling_overhead"] = r.coupling_overhead;
  j["seconds_per_step_median"] = {{"coupled", r.t_coupled_median}, {"pure_lbm", r.t_pure_lbm_median}};
  j["first_mapping_s"] = r.t_initial_map;  // every particle's cover and the tables, once
  j["mlups_coupled_2t"] = r.mlups_coupled_2t;
  j["mlups_pure_lbm"] = r.mlups_pure;
  if (o.json) std::printf("%s\n", j.dump(2).c_str());
  else std::printf("%s\n", r.text.c_str());
  return 0;
}

}  // namespace

int run_bench(const Options& o) {
  const std::string& what = o.positional.at(0);
  if (what == "dem") return bench_dem(o);
  if (what == "coupled") return bench_coupled(o);
  return bench_lbm(o);
}

}  // namespace softsand::app
