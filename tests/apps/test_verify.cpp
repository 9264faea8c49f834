// `softsand verify` at library level (apps/verify.hpp): the quick Hertz convergence order,
// the exact TRT Poiseuille, the order fit, and stability runs that must be stopped by the
// watchdog (exit code 3 semantics) with a cause, or be stable at the automatic time step;
// the quick coupled studies through run_verify (verify.json).
#include "apps/verify.hpp"
#include "apps/studies/packing.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace softsand::app::verify;

TEST_CASE("verify: observed order of synthetic data") {
  std::vector<RunResult> runs;
  for (double h : {0.1, 0.05, 0.025}) runs.push_back({h, 3.0 * h * h, 0, 0, {}});
  const auto o = observed_order(runs, false);
  REQUIRE(o);
  CHECK(*o == doctest::Approx(2.0).epsilon(1e-12));
  std::vector<RunResult> res;
  for (double n : {8.0, 16.0, 32.0}) res.push_back({n, 1.0 / (n * n), 0, 0, {}});
  REQUIRE(observed_order(res, true));
  CHECK(*observed_order(res, true) == doctest::Approx(2.0).epsilon(1e-12));
  // Round-off errors give no order.
  std::vector<RunResult> flat{{8, 1e-15, 0, 0, {}}, {16, 3e-15, 0, 0, {}}};
  CHECK_FALSE(observed_order(flat, true));
}

TEST_CASE("verify: Hertz impact converges at second order in dt") {
  const Benchmark b = hertz_impact(true);
  REQUIRE(b.observed_order);
  CHECK(*b.observed_order == doctest::Approx(2.0).epsilon(0.15));
  CHECK(b.runs.back().error < 1e-4);
  for (const auto& r : b.runs) CHECK(std::isfinite(r.wall_s));
}

TEST_CASE("verify: cohesive pair settles on the analytic root") {
  const Benchmark b = cohesive_pair(true);
  CHECK_FALSE(b.expected_order);
  for (const auto& r : b.runs) CHECK(r.error < 1e-8);
}

TEST_CASE("verify: TRT Poiseuille is exact, no order fitted") {
  const Benchmark b = poiseuille(true, true);
  CHECK_FALSE(b.observed_order);
  for (const auto& r : b.runs) CHECK(r.error < 1e-10);
}

TEST_CASE("verify: stiff DEM pair far above the Rayleigh time is stopped with a cause") {
  // Y = 1e6 Pa, 10 m/s, e = 0.01, dt = 1 t_R: the watchdog stops it (runaway motion), and
  // check_time_step would have refused the dt up front.
  const StabilityCase c = dem_case("pair", 1e6, 0.01, 0.0, 10.0, 1.0, true);
  CHECK(c.outcome == "stopped");
  CHECK(c.exit_code == 3);
  CHECK(c.cause.find("dem watchdog") != std::string::npos);
  CHECK(c.pre_check == "refused");
}

TEST_CASE("verify: automatic time step is stable and accurate for a stiff cohesive pair") {
  const StabilityCase c = dem_case("pair", 1e10, 0.055, 3e5, 1.0, -1, true);
  CHECK(c.outcome == "stable");
  CHECK_FALSE(c.silent_failure);
  CHECK(c.accuracy < 0.05);
}

TEST_CASE("verify: LBM BGK at tau = 0.5 + 1e-5, Mach 0.3 is stopped, tau = 0.5 is refused") {
  const StabilityCase c = lbm_case(softsand::lbm::CollisionKind::bgk, 0.5 + 1e-5, 0.3, true);
  CHECK(c.outcome == "stopped");
  CHECK(c.exit_code == 3);
  CHECK(c.cause.find("cell (") != std::string::npos);
  const StabilityCase r = lbm_case(softsand::lbm::CollisionKind::bgk, 0.5, 0.05, true);
  CHECK(r.outcome == "stopped");
  CHECK(r.exit_code == 2);
  const StabilityCase s = lbm_case(softsand::lbm::CollisionKind::regularized, 0.6, 0.1, true);
  CHECK(s.outcome == "stable");
  CHECK_FALSE(s.silent_failure);
}

TEST_CASE("random dense pack of the paper's sand: porosity, no lasting overlap, reproducible at any thread count") {
  using namespace softsand::coupling;
  RandomPackSpec spec;
  const RandomPack a = random_dense_pack(spec);
  REQUIRE(a.centre.size() == 72);
  CHECK(a.porosity == doctest::Approx(0.4).epsilon(1e-9));
  CHECK(a.max_overlap <= spec.overlap_tolerance);
  double lo = 1e9, hi = 0, mean = 0;
  for (double d : a.diameter) {
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    mean += d / double(a.diameter.size());
  }
  CHECK(mean == doctest::Approx(1.0).epsilon(1e-12));  // lengths in mean diameters
  CHECK(lo * a.mean_diameter_m >= 0.9e-3 - 1e-12);     // the paper's bounds
  CHECK(hi * a.mean_diameter_m <= 1.8e-3 + 1e-12);
  CHECK(a.box > 3 * hi);                                // the DEM's periodic grid
  for (const softsand::Vec3& x : a.centre)
    for (int k = 0; k < 3; ++k) {
      CHECK(x[k] >= 0);
      CHECK(x[k] < a.box);
    }
  // The same pack on one thread.
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const RandomPack b = random_dense_pack(spec);
  REQUIRE(b.centre.size() == a.centre.size());
  bool same = true;
  for (std::size_t i = 0; i < a.centre.size(); ++i) same = same && a.centre[i] == b.centre[i] && a.diameter[i] == b.diameter[i];
  CHECK(same);
  // Another seed, another pack.
  spec.seed = 19;
  const RandomPack c = random_dense_pack(spec);
  CHECK(c.centre[0] != a.centre[0]);
  // A porosity below random close packing is refused.
  spec.porosity = 0.3;
  CHECK_THROWS_AS(random_dense_pack(spec), softsand::InputError);
}

TEST_CASE("verify --quick --only coupled: the coupled studies in verify.json") {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("softsand_verify_coupled_" + std::to_string(getpid()));
  fs::remove_all(out);
  softsand::app::Options o;
  o.command = "verify";
  o.quick = true;
  o.out_dir = out.string();
  o.positional = {"coupled"};
  const int rc = softsand::app::run_verify(o, 2);
  CHECK(rc == 0);
  std::ifstream in(out / "verify.json");
  REQUIRE(in);
  const nlohmann::json doc = nlohmann::json::parse(in);
  auto bench = [&](const std::string& name) -> const nlohmann::json* {
    for (const auto& b : doc["benchmarks"])
      if (b["name"] == name) return &b;
    return nullptr;
  };
  for (const char* name : {"coupled_drag_c0.125", "coupled_drag_c0.216", "coupled_drag_c0.343",
                           "coupled_permeability", "coupled_pack_sc1", "coupled_settling_E2"}) {
    CAPTURE(name);
    const nlohmann::json* b = bench(name);
    REQUIRE(b != nullptr);
    REQUIRE_FALSE((*b)["runs"].empty());
    for (const auto& r : (*b)["runs"]) {
      REQUIRE(r["error"].is_number());  // null when not finite or not converged
      CHECK(std::isfinite(r["error"].get<double>()));
      CHECK(r["wall_s"].get<double>() > 0);
    }
    CHECK((*b)["ok"].get<bool>());
  }
  // Drag at c = 0.125 and 8 cells per diameter: K/K_ZH - 1 = -13.6% (PSM, TRT tau = 1;
  // coupling/README.md); the bound fails if the drag degrades by a few percent.
  const nlohmann::json* d = bench("coupled_drag_c0.125");
  REQUIRE(d != nullptr);
  bool found = false;
  for (const auto& r : (*d)["runs"])
    if (r["resolution"].get<double>() == 8) {
      found = true;
      CHECK(std::abs(r["signed_error"].get<double>()) < 0.16);
      CHECK(r["signed_error"].get<double>() < 0);  // PSM penetration: below Zick & Homsy
    }
  CHECK(found);
  // The random pack of the paper's sand, default PSM: the 6-cell permeability within the
  // bound of the 12-cell one and above it (measured +88%: the PSM lets fluid through the
  // partly covered cells), and the grains' summed drag balancing the applied body force.
  const nlohmann::json* pack = bench("coupled_pack_sc1");
  REQUIRE(pack != nullptr);
  REQUIRE((*pack)["runs"].size() == 2);
  CHECK((*pack)["ok"].get<bool>());
  for (const auto& r : (*pack)["runs"]) {
    CHECK(r["converged"].get<double>() == 1);
    CHECK(std::abs(r["drag_over_applied"].get<double>() - 1) < 1e-4);
    CHECK(r["drag_over_pressure"].get<double>() > 1.0);  // partly covered cells are driven as fluid
    CHECK(r["drag_over_pressure"].get<double>() < 1.4);
    CHECK(r["porosity"].get<double>() == doctest::Approx(0.4).epsilon(1e-3));
    CHECK(r["ratio_kc"].get<double>() > 0.5);
  }
  const nlohmann::json& coarse = (*pack)["runs"][1];
  CHECK(coarse["resolution"].get<double>() == 6);
  CHECK(coarse["signed_error"].get<double>() > 0.75);
  CHECK(coarse["signed_error"].get<double>() < 1.0);
  // The stiff 0.1 cP case is refused with a reason and the needed resolution.
  REQUIRE(doc["coupled_stiff"].size() == 2);
  for (const auto& v : doc["coupled_stiff"]) {
    CHECK(v["refused"].get<bool>());
    CHECK(v["ok"].get<bool>());
    CHECK_FALSE(v["reason"].get<std::string>().empty());
    CHECK(v["cells_per_diameter_for_stability"].get<double>() > 6);
  }
  CHECK(fs::exists(out / "coupled_drag.png") == fs::exists(out / "coupled_settling_E2.png"));
  fs::remove_all(out);
}
