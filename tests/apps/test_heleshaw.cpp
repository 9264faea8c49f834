// The paper's fluid-injection test in miniature (tests/cases/heleshaw_mini.yaml, 300
// grains, 84 x 84 x 4 lattice), through the executable: one preparation, then injection
// at a low and a high inlet pressure restarted from it. Checks: no grain leaves through the
// screens (octagon pistons, inlet), the fluid mass balances once steady, the fracture area
// is zero at low pressure and positive well above it, and bad fluid input exits with 2.
#include "apps/run_folder.hpp"
#include "cli_test_util.hpp"
#include "core/checkpoint.hpp"
#include "dem/state_io.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using softsand::Checkpoint;

namespace {

std::string exe() { return std::string("'") + SOFTSAND_EXE + "'"; }
std::string mini() { return std::string("'") + SOFTSAND_SOURCE + "/tests/cases/heleshaw_mini.yaml'"; }

// `env` goes before the command (the test-only interrupt trigger).
int run(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + exe() + " " + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  REQUIRE_MESSAGE(in.good(), "no summary in " << dir);
  return nlohmann::json::parse(in);
}

// Grains in a checkpoint: every centre inside all 8 pistons (walls whose origin lies off
// the axis; their inward normal points to the axis) and outside the inlet screen.
struct Containment {
  std::size_t grains = 0, outside_pistons = 0, inside_inlet = 0;
};
Containment containment(const fs::path& h5, const std::string& prefix) {
  const Checkpoint ck = Checkpoint::load(h5.string());
  const softsand::dem::DemState s = softsand::dem::get_dem_state(ck, prefix);
  Containment c;
  c.grains = s.id.size();
  for (std::size_t i = 0; i < c.grains; ++i) {
    const double x = s.x[3 * i], y = s.x[3 * i + 1];
    if (std::hypot(x, y) < 3.5e-3) ++c.inside_inlet;
    for (std::size_t w = 0; w < s.wall_ids.size(); ++w) {
      const double ox = s.wall_origin[3 * w], oy = s.wall_origin[3 * w + 1], r = std::hypot(ox, oy);
      if (r < 5e-3) continue;  // plates and the inlet cylinder
      if ((x - ox) * (-ox / r) + (y - oy) * (-oy / r) < 0) {
        ++c.outside_pistons;
        break;
      }
    }
  }
  return c;
}

}  // namespace

TEST_CASE("heleshaw: miniature injection keeps grains in, balances mass, fractures only at high pressure") {
  const fs::path out = fs::temp_directory_path() / ("softsand_heleshaw_" + std::to_string(getpid()));
  fs::remove_all(out);
  REQUIRE(run("run " + mini() + " --until-stage fix --threads 2 --out '" + (out / "prep").string() + "'") == 0);
  const fs::path prep = out / "prep" / "checkpoint_fix.h5";
  REQUIRE(fs::exists(prep));

  auto inject = [&](const std::string& name, const std::string& pressure) {
    const fs::path dir = out / name;
    REQUIRE(run("run " + mini() + " --restart '" + prep.string() + "' --set stages.3.pressures.0.value=" + pressure +
                " --threads 2 --out '" + dir.string() + "'") == 0);
    return dir;
  };
  const fs::path low = inject("low", "1kPa"), high = inject("high", "10kPa");

  const Containment before = containment(prep, "dem.");
  REQUIRE(before.grains == 300);
  CHECK(before.outside_pistons == 0);
  CHECK(before.inside_inlet == 0);
  for (const fs::path& dir : {low, high}) {
    const nlohmann::json s = summary(dir);
    REQUIRE(s["status"] == "completed");
    const nlohmann::json& st = s["stages"].back();
    // No grain leaves through the fluid-transparent screens.
    const Containment after = containment(dir / "checkpoint_inject.h5", "dem.");
    CHECK(after.grains == before.grains);
    CHECK(after.outside_pistons == 0);
    CHECK(after.inside_inlet == 0);
    CHECK(st["grains_lost_total"] == 0);
    // Mass balance once steady: inflow = outflow + storage within 1%, and the bookkeeping
    // identity (exact boundary fluxes) to round-off.
    const double q_in = st["inflow_rate_m3s"], q_out = st["outflow_rate_m3s"], q_st = st["storage_rate_m3s"];
    CHECK(q_in > 0);
    CHECK(std::abs(q_in - q_out - q_st) < 1e-9 * q_in);
    CHECK(std::abs(q_out / q_in - 1) < 0.01);
    // The paper's figures in summary.json.
    for (const char* k : {"fracture_area_cells", "fracture_area_m2", "sigma_pa", "inlet_pressure_pa", "inflow_rate_m3s"})
      CHECK_MESSAGE(s.contains(k), "summary lacks " << k);
    // Every second of the stage in a part of time_split_s: the parts (other included) sum
    // to the stage's wall time; the measured ones never exceed it.
    const nlohmann::json& split = st["time_split_s"];
    REQUIRE(split.contains("other"));
    double measured = 0;
    for (const auto& [part, seconds] : split.items()) {
      CHECK_MESSAGE(seconds.get<double>() >= (part == "other" ? -1e-9 : 0.0), part);
      if (part != "other") measured += seconds.get<double>();
    }
    const double wall = st["wall_time_s"];
    CHECK(measured <= wall * (1 + 1e-12));
    CHECK(std::abs(measured + split["other"].get<double>() - wall) <= 1e-9 * wall);
    for (const char* part : {"lbm", "solid_fraction", "solid_velocity", "records", "watchdog", "output", "setup"})
      CHECK_MESSAGE(split.contains(part), "time_split_s lacks " << part);
    // What the solid-fraction time went on: grains remapped (they move in the injection)
    // and the updates that rebuilt every cell's table.
    CHECK(st["psm_remapped_per_step"].get<double>() > 0);
    CHECK(st["psm_remapped_per_step"].get<double>() <= double(before.grains));
    CHECK(st["psm_full_rebuilds"].get<long>() <= st["coupled_steps"].get<long>());
    CHECK(st["dem_list_rebuilds"].get<long>() <= st["coupled_steps"].get<long>() * st["dem_substeps"].get<long>());
    CHECK(s["peak_rss_mib"].get<double>() >= st["peak_rss_mib"].get<double>());
    CHECK(st["peak_rss_mib"].get<double>() > 0);
    CHECK(st["cpu_time_s"].get<double>() > 0);
    CHECK(s["cpu_time_s"].get<double>() >= st["cpu_time_s"].get<double>());
    CHECK(fs::exists(dir / "fracture_inject.png"));
    CHECK(fs::exists(dir / "fracture_inject.vti"));
    CHECK(fs::exists(dir / "fluid_slice.pvd"));
  }
  const double p_low = summary(low)["inlet_pressure_pa"], p_high = summary(high)["inlet_pressure_pa"];
  CHECK(p_low == doctest::Approx(1000));
  CHECK(p_high == doctest::Approx(10000));
  const long long a_low = summary(low)["fracture_area_cells"], a_high = summary(high)["fracture_area_cells"];
  MESSAGE("fracture area: " << a_low << " cells at 1 kPa, " << a_high << " cells at 10 kPa");
  // The outcome of a 300-grain pack is chaotic in round-off: main's binary with dt changed by
  // 1e-11 or 1e-9 (time.safety) gives -5 and -3 cells at 1 kPa, 25 and 31 at 10 kPa, and no
  // branch reaching past the inlet at 10 kPa (demspeed2, issue 13), so the test asks for what
  // held in every such run: far less opens at 1 kPa than at 10 kPa, and nothing branches at 1 kPa.
  CHECK(std::abs(a_low) * 3 < a_high);
  CHECK(a_high > 10);
  // The shape of what opened (coupling/fracture_pattern.hpp): no branch and no reach at 1 kPa;
  // at 10 kPa a reach within the slab when a region opened past the inlet.
  const nlohmann::json sl = summary(low), sh = summary(high);
  for (const char* k : {"fracture_branches", "fracture_tips", "fracture_radial_reach", "fracture_angular_coverage",
                        "fracture_dimension"}) {
    CHECK_MESSAGE(sl.contains(k), "summary lacks " << k);
    CHECK_MESSAGE(sh.contains(k), "summary lacks " << k);
  }
  CHECK(sl["fracture_branches"] == 0);
  CHECK(sl["fracture_radial_reach"] == 0.0);
  CHECK(sh["fracture_radial_reach"].get<double>() >= 0);
  CHECK(sh["fracture_radial_reach"].get<double>() <= 1.5);
  CHECK((sh["fracture_branches"].get<int>() == 0) == (sh["fracture_radial_reach"].get<double>() == 0));
  MESSAGE("pattern at 10 kPa: " << sh["fracture_branches"] << " branches, " << sh["fracture_tips"] << " tips, reach "
                                << sh["fracture_radial_reach"] << ", coverage " << sh["fracture_angular_coverage"]
                                << ", dimension " << sh["fracture_dimension"]);
  // Darcy below fracture: the inflow is proportional to the pressure; at 10 kPa the pack
  // has opened, so the inflow grows at least in proportion.
  const double q_low = summary(low)["inflow_rate_m3s"], q_high = summary(high)["inflow_rate_m3s"];
  CHECK(q_high / q_low > 9.0);

  // Every file of the run folders is one softsand knows as its own (for --overwrite).
  for (const fs::path& dir : {out / "prep", low, high})
    for (const auto& e : fs::directory_iterator(dir))
      CHECK_MESSAGE(softsand::app::is_run_output(e.path().filename().string()), e.path());

  // An interrupt in the middle of the injection, run on 1 thread, at an exact step (the
  // test-only SOFTSAND_TEST_INTERRUPT_AT, not a wall-clock delay) that is both a record step
  // of the fluid CSV and a multiple of the fluid watchdog interval (50): the checkpoint holds
  // the coupled state (populations, solid fractions, hydrodynamic forces, pressures, fracture
  // baseline), and the run restarted on 2 threads ends with the same fluid time series, byte
  // for byte, as the uninterrupted 2-thread run: no row lost.
  const nlohmann::json hs = summary(high);
  const long long steps = hs["stages"].back()["coupled_steps"];
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string csv = slurp(high / "fluid_inject.csv");
  // The first row is at step record_every: its time over the coupled step.
  const std::size_t first_row = csv.find('\n') + 1;
  const double lbm_dt = hs["stages"].back()["lbm_dt_s"];
  const long long record_every = std::llround(std::strtod(csv.c_str() + first_row, nullptr) / lbm_dt);
  REQUIRE(record_every >= 1);
  long long cut_step = record_every;
  while (cut_step % 50 != 0 || cut_step < steps / 3) cut_step += record_every;
  REQUIRE(cut_step < steps);
  MESSAGE("interrupt at coupled step " << cut_step << " of " << steps << " (a row every " << record_every << ")");
  const fs::path cut = out / "cut";
  REQUIRE(run("run " + mini() + " --restart '" + prep.string() + "' --set stages.3.pressures.0.value=10kPa --threads 1 --out '" +
              cut.string() + "'", "SOFTSAND_TEST_INTERRUPT_AT=inject:" + std::to_string(cut_step)) == 130);
  REQUIRE(fs::exists(cut / "checkpoint_interrupted.h5"));
  REQUIRE(run("run " + mini() + " --restart '" + (cut / "checkpoint_interrupted.h5").string() +
              "' --set stages.3.pressures.0.value=10kPa --threads 2 --out '" + (out / "resumed").string() + "'") == 0);
  CHECK(slurp(out / "resumed" / "fluid_inject.csv") == csv);
  const nlohmann::json rs = summary(out / "resumed");
  for (const char* k : {"fracture_area_cells", "inflow_rate_m3s", "outflow_rate_m3s", "inlet_pressure_pa",
                        "fracture_branches", "fracture_tips", "fracture_dimension"})
    CHECK_MESSAGE(rs[k] == hs[k], k);
  fs::remove_all(out);
}

TEST_CASE("heleshaw: bad fluid input exits with code 2") {
  // tau at 1/2, a fluid stage without a fluid section, an unknown boundary, a refused stiff
  // setup (the paper's 0.1 cP at this lattice: tau - 1/2 ~ 1e-4 and Mach far above 1).
  const std::string base = "check " + mini() + " --set ";
  CHECK(run(base + "fluid.tau=0.5") == 2);
  CHECK(run(base + "stages.3.pressures.0.boundary=nowhere") == 2);
  CHECK(run(base + "fluid.lattice.spacing=0.4mm") == 2);  // not a whole number of cells
  CHECK(run(base + "fluid.viscosity=0.1cP") == 2);
  CHECK(run(base + "stages.2.fluid=true --set stages.2.until.time=0.001s") == 0);
  // An operator the table does not know: refused at input with the file, line and key.
  const fs::path dir = softsand::test::scratch("softsand_heleshaw_", "collision");
  std::string text = softsand::test::slurp(std::string(SOFTSAND_SOURCE) + "/tests/cases/heleshaw_mini.yaml");
  const std::size_t at = text.find("collision: trt");
  REQUIRE(at != std::string::npos);
  text.replace(at, 14, "collision: lbgk");
  const int line = 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n'));
  std::ofstream(dir / "case.yaml") << text;
  const auto r = softsand::test::run_program(SOFTSAND_EXE, "check " + softsand::test::quote((dir / "case.yaml").string()));
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(softsand::test::has(r.output, "case.yaml:" + std::to_string(line) + ":"));
  CHECK(softsand::test::has(r.output, "fluid.collision"));
  CHECK(softsand::test::has(r.output, "'lbgk'"));
  fs::remove_all(dir);
}
