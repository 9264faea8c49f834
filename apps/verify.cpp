// `softsand verify`: the command. It runs the selected scenes (verify_scenes.cpp,
// verify_coupled_studies.cpp, verify_stability.cpp), writes their outputs
// (verify_writers.cpp) and decides the exit code. See verify.hpp.
#include "apps/verify.hpp"

#include "apps/verify_writers.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/json_output.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace softsand::app {

namespace fs = std::filesystem;
using nlohmann::json;
using verify::fmtg;
using verify::output_benchmark;
using verify::output_drag;
using verify::output_settling;
using verify::output_stability;
using verify::output_stiff;

int run_verify(const Options& o, int threads) {
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path dir = o.out_dir.empty() ? fs::path("runs/verify") : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("verify: cannot create " + dir.string() + ": " + ec.message());

  std::vector<std::string> names = {"hertz_impact",         "cohesive_pair",    "poiseuille_bgk",
                                          "poiseuille_trt",       "taylor_green",     "coupled_drag",
                                          "coupled_permeability", "coupled_settling", "coupled_stiff",
                                          "stability_dem",        "stability_lbm"};
  for (const auto& n : verify::coupled_pack_names()) names.push_back(n);
  const std::string only = o.positional.empty() ? std::string() : o.positional[0];
  auto selected = [&](const std::string& n) { return only.empty() || n.rfind(only, 0) == 0; };
  if (!only.empty() && std::none_of(names.begin(), names.end(), selected)) {
    std::string list;
    for (const auto& n : names) list += " " + n;
    throw InputError("verify: unknown benchmark '" + only + "'; known (a prefix selects several):" + list +
                     " (stability: both stability studies, poiseuille: both operators, coupled: the coupled "
                     "studies)");
  }
  std::printf("softsand verify%s: %d threads, output in %s\n", o.quick ? " --quick" : "", threads, dir.string().c_str());

  json doc;
  doc["quick"] = o.quick;
  doc["threads"] = threads;
  doc["benchmarks"] = json::array();
  doc["stability"] = json::array();
  doc["coupled_stiff"] = json::array();
  bool ok = true;
  const lbm::Precision fluid_precision =
      o.fluid_single ? lbm::Precision::single_precision : lbm::Precision::double_precision;
  doc["fluid_precision"] = lbm::precision_name(fluid_precision);
  std::string md = std::string("# softsand verify") + (o.quick ? " --quick" : "") +
                   (o.fluid_single ? " --fluid-precision single" : "") + "\n";
  std::vector<verify::Benchmark> benches;
  if (selected("hertz_impact")) benches.push_back(verify::hertz_impact(o.quick));
  if (selected("cohesive_pair")) benches.push_back(verify::cohesive_pair(o.quick));
  if (selected("poiseuille_bgk")) benches.push_back(verify::poiseuille(false, o.quick, fluid_precision));
  if (selected("poiseuille_trt")) benches.push_back(verify::poiseuille(true, o.quick, fluid_precision));
  if (selected("taylor_green")) benches.push_back(verify::taylor_green(o.quick, fluid_precision));
  for (const auto& b : benches) {
    output_benchmark(dir, b, doc, md);
    if (!verify::benchmark_ok(b)) {
      ok = false;
      std::printf("  ** %s: observed order does not match the expected one\n", b.name.c_str());
    }
  }

  // Coupled LBM-DEM studies.
  std::vector<verify::Benchmark> coupled;
  if (selected("coupled_drag")) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto drag = verify::coupled_drag(o.quick, fluid_precision);
    output_drag(dir, drag, doc, md);
    coupled.insert(coupled.end(), drag.begin(), drag.end());
    std::printf("  coupled_drag: %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (selected("coupled_permeability")) {
    coupled.push_back(verify::coupled_permeability(o.quick));
    output_benchmark(dir, coupled.back(), doc, md);
  }
  for (auto& b : verify::coupled_pack(o.quick, selected)) {
    coupled.push_back(std::move(b));
    output_benchmark(dir, coupled.back(), doc, md);
  }
  if (selected("coupled_settling"))
    for (const auto& st : verify::coupled_settling(o.quick, fluid_precision)) {
      output_settling(dir, st, doc, md);
      coupled.push_back(st.bench);
    }
  for (const auto& b : coupled)
    if (!verify::benchmark_ok(b)) {
      ok = false;
      std::printf("  ** %s: the finest run's error %s exceeds its bound %s\n", b.name.c_str(),
                  b.runs.empty() ? "(none)" : fmtg(b.runs.back().error).c_str(),
                  b.max_error ? fmtg(*b.max_error).c_str() : "-");
    }
  if (selected("coupled_stiff")) {
    const auto vs = verify::coupled_stiff();
    output_stiff(vs, doc, md);
    for (const auto& v : vs)
      if (!v.ok) {
        ok = false;
        std::printf("  ** coupled_stiff (%s): not refused with a reason\n", v.collision.c_str());
      }
  }

  std::vector<verify::StabilityCase> cases;
  if (selected("stability_dem")) {
    auto c = verify::stability_dem(o.quick);
    cases.insert(cases.end(), c.begin(), c.end());
  }
  if (selected("stability_lbm")) {
    auto c = verify::stability_lbm(o.quick);
    cases.insert(cases.end(), c.begin(), c.end());
  }
  if (!cases.empty()) {
    int stable = 0, stopped = 0, silent = 0, inaccurate = 0;
    std::printf("\nstability envelope: %zu runs\n", cases.size());
    for (const auto& c : cases) {
      (c.outcome == "stable" ? stable : stopped)++;
      if (c.inaccurate && !c.silent_failure && c.pre_check != "refused") {
        ++inaccurate;
        std::printf("  inaccurate (not a blow-up): %s: %s\n", c.name.c_str(), c.cause.substr(0, 120).c_str());
      }
      if (c.silent_failure) {
        ++silent;
        std::printf("  ** SILENT FAILURE: %s: %s\n", c.name.c_str(), c.silent_reason.c_str());
      }
    }
    std::printf("  %d stable, %d stopped, %d silent failures, %d inaccurate at an accepted dt (table: %s)\n", stable,
                stopped, silent, inaccurate,
                (dir / "stability.csv").string().c_str());
    if (silent > 0) ok = false;
    output_stability(dir, cases, doc, md);
  }
  doc["ok"] = ok;
  doc["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  write_json_atomic(dir / "verify.json", doc);
  {
    char line[160];
    std::snprintf(line, sizeof line, "\nWall time of this verify: %.1f s on %d threads.\n", doc["wall_s"].get<double>(),
                  threads);
    md += line;
  }
  write_file_atomic(dir / "summary.md", md);
  std::printf("\nverify: %s in %.1f s; %s\n", ok ? "all checks passed" : "CHECKS FAILED", doc["wall_s"].get<double>(),
              (dir / "verify.json").string().c_str());
  return ok ? 0 : 1;
}

}  // namespace softsand::app
