// The paper's UCS protocol in miniature (400 grains, all stages), through the executable:
// the pistons reach F_lat, grains outside the cut cylinder are gone, the stress-strain
// curve has a peak, the strength is nil without cohesion and grows with it.
#include "apps/loading_rise.hpp"
#include "apps/sweep.hpp"
#include "core/checkpoint.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Csv {
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& n) const {
    const auto it = std::find(cols.begin(), cols.end(), n);
    REQUIRE_MESSAGE(it != cols.end(), "missing column " << n);
    return static_cast<std::size_t>(it - cols.begin());
  }
};

Csv read_csv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  REQUIRE_MESSAGE(in.good(), "cannot read " << p);
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string x; std::getline(h, x, ',');) c.cols.push_back(x);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> r;
    for (std::string x; std::getline(ss, x, ',');) r.push_back(std::strtod(x.c_str(), nullptr));
    c.rows.push_back(r);
  }
  return c;
}

// The summary entry of the compress stage of a run folder.
nlohmann::json compress_stage(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  REQUIRE_MESSAGE(in.good(), "no summary in " << dir);
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const auto& st : s["stages"])
    if (st["name"] == "compress") return st;
  FAIL("no compress stage in " << dir);
  return {};
}

}  // namespace

TEST_CASE("ucs: miniature protocol over Ch = 0, 1e5, 3e5 Pa") {
  // One folder per process: test runs of other checkouts on the same machine use the same name.
  const fs::path out = fs::temp_directory_path() / ("softsand_ucs_mini_" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::string cmd = "'";
  cmd.append(SOFTSAND_EXE).append("' sweep '").append(SOFTSAND_SOURCE);
  // A --set of the sweep command reaches every run (here a key with no effect on the physics).
  cmd.append("/tests/cases/ucs_mini_sweep.yaml' --set stages.4.vtk_every=0 --out '").append(out.string());
  cmd.append("' >/dev/null 2>&1");
  REQUIRE(std::system(cmd.c_str()) == 0);
  for (const char* run : {"prep_F0", "run_F0_Ch0", "run_F0_Ch2"}) {
    std::ifstream resolved(out / run / "case.resolved.yaml");
    const std::string text((std::istreambuf_iterator<char>(resolved)), std::istreambuf_iterator<char>());
    CHECK_MESSAGE(text.find("# --set stages.4.vtk_every=0\n") != std::string::npos, run);
  }

  // (a) the pistons reach F_lat: 8 pistons at 0.4 N each.
  const Csv compact = read_csv(out / "prep_F0" / "stage_compact.csv");
  const double pistons = compact.rows.back()[compact.col("load_pistons_n")];
  CHECK(pistons == doctest::Approx(8 * 0.4).epsilon(0.02));

  // (c) the cut keeps exactly the grains whose centres were inside the 5 mm cylinder.
  const softsand::Checkpoint before = softsand::Checkpoint::load(out / "run_F0_Ch2" / "checkpoint_unload.h5");
  const softsand::Checkpoint after = softsand::Checkpoint::load(out / "run_F0_Ch2" / "checkpoint_core.h5");
  const auto& xb = before.reals("dem.x");
  std::size_t inside = 0;
  for (std::size_t i = 0; i + 2 < xb.size(); i += 3) inside += std::hypot(xb[i], xb[i + 1]) <= 5e-3 ? 1 : 0;
  const std::size_t kept = after.reals("dem.x").size() / 3;
  CHECK(kept == inside);
  CHECK(kept < xb.size() / 3);
  CHECK(kept > 100);

  // (d) the stress-strain curve of the cemented sample has a peak: it falls after it.
  const Csv ss = read_csv(out / "run_F0_Ch2" / "stress_strain.csv");
  const std::size_t is = ss.col("axial_stress_pa");
  std::size_t ipeak = 0;
  for (std::size_t i = 0; i < ss.rows.size(); ++i)
    if (ss.rows[i][is] > ss.rows[ipeak][is]) ipeak = i;
  const double peak = ss.rows[ipeak][is];
  CHECK(ipeak + 5 < ss.rows.size());
  CHECK(ss.rows.back()[is] < 0.9 * peak);

  // Strength: nil without cohesion (within noise), growing with Ch.
  const Csv sweep = read_csv(out / "sweep.csv");
  REQUIRE(sweep.rows.size() == 3);
  const std::size_t iu = sweep.col("ucs_pa");
  const double u0 = sweep.rows[0][iu], u1 = sweep.rows[1][iu], u3 = sweep.rows[2][iu];
  MESSAGE("UCS at Ch = 0, 1e5, 3e5 Pa: " << u0 << ", " << u1 << ", " << u3 << " Pa");
  // The UCS is the peak of every step, the CSV's the peak of its rows: never above it.
  CHECK(u3 >= peak);
  CHECK(u3 == doctest::Approx(peak).epsilon(0.02));
  CHECK(u0 < 0.05 * u3);
  CHECK(u1 > u0);
  CHECK(u3 > 5 * u1);
  CHECK(fs::exists(out / "sweep.json"));

  // The compression again from the sample's checkpoint: with 10x fewer CSV rows the UCS and
  // its strain are the same numbers (taken from every step), and the post-peak stop ends the
  // loading once the stress is below 60% of the peak, at least 1% strain after it.
  const fs::path core = out / "run_F0_Ch2" / "checkpoint_core.h5";
  auto compress = [&](const std::string& name, const std::string& sets) {
    std::string c = "'";
    c.append(SOFTSAND_EXE).append("' run '").append(SOFTSAND_SOURCE).append("/tests/cases/ucs_mini.yaml' --restart '");
    c.append(core.string()).append("' --set stages.0.walls.0.servo.force=0.4 --set stages.1.cohesion=3e5 ");
    c.append(sets).append(" --out '").append((out / name).string()).append("' >/dev/null 2>&1");
    REQUIRE(std::system(c.c_str()) == 0);
    return compress_stage(out / name);
  };
  const nlohmann::json coarse = compress("coarse", "--set stages.4.record_every=0.003");
  const nlohmann::json full = compress_stage(out / "run_F0_Ch2");
  CHECK(coarse["ucs_pa"].get<double>() == full["ucs_pa"].get<double>());
  CHECK(coarse["strain_at_peak"].get<double>() == full["strain_at_peak"].get<double>());
  // The loading's CPU seconds beside its wall seconds (how they compare depends on the
  // machine's load, so only their presence is asserted).
  CHECK(full["cpu_time_s"].get<double>() > 0);
  CHECK(full["wall_time_s"].get<double>() > 0);
  const nlohmann::json stopped = compress("post_peak", "--set stages.4.until.post_peak.drop=0.4");
  CHECK(stopped["end_reason"] == "post-peak drop");
  const double e_peak = stopped["strain_at_peak"].get<double>(), ucs = stopped["ucs_pa"].get<double>();
  CHECK(stopped["final_strain"].get<double>() >= e_peak + 0.01);
  CHECK(stopped["final_strain"].get<double>() < 0.08);
  const Csv pp = read_csv(out / "post_peak" / "stress_strain.csv");
  // The step that ended the stage was below 60% of the peak; its row may lie a few steps before.
  CHECK(pp.rows.back()[pp.col("axial_stress_pa")] < 0.65 * ucs);
  // How the cement failed: the bonds broken grow from the start of the loading to its end.
  const std::size_t ib = pp.col("broken_bond_fraction");
  const double at_start = stopped["broken_bond_fraction_at_start"].get<double>();
  CHECK(pp.rows.front()[ib] == doctest::Approx(at_start).epsilon(0.05));
  CHECK(stopped["broken_bond_fraction_final"].get<double>() > at_start);
  CHECK(stopped["broken_bond_fraction_at_peak"].get<double>() >= at_start);

  // The seating: a sample squeezed between the plates (as the cut leaves ucs_small, at half
  // its peak) is released to a small seating load before the loading, so that its curve
  // starts below 5% of its peak; E50 is half the peak over the strain where it was reached.
  std::string seated;
  {
    std::ifstream in(std::string(SOFTSAND_SOURCE) + "/tests/cases/ucs_mini.yaml");
    std::stringstream b;
    b << in.rdbuf();
    seated = b.str();
  }
  const std::size_t at = seated.find("  - name: compress");
  REQUIRE(at != std::string::npos);
  seated = seated.substr(0, at) +
           "  - name: squeeze\n    walls:\n      - {wall: top, servo: {force: 0.03 N, max_speed: 0.01 m/s}}\n"
           "    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}\n"
           "  - name: seat\n    walls:\n      - {wall: top, servo: {force: 0.7e-3 N, max_speed: 0.01 m/s}}\n"
           "    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}\n"
           "  - name: compress\n    strain_wall: top\n    walls:\n      - {wall: top, velocity: [0, 0, -5 mm/s]}\n"
           "    until: {strain: 0.08, post_peak: {drop: 0.4, after_strain: 0.01}}\n";
  const fs::path seated_case = out / "ucs_mini_seated.yaml";
  std::ofstream(seated_case) << seated;
  {
    std::string c = "'";
    c.append(SOFTSAND_EXE).append("' run '").append(seated_case.string()).append("' --restart '").append(core.string());
    c.append("' --set stages.0.walls.0.servo.force=0.4 --set stages.1.cohesion=3e5 --threads 2 --out '");
    c.append((out / "seated").string()).append("' >/dev/null 2>&1");
    REQUIRE(std::system(c.c_str()) == 0);
  }
  const Csv squeeze = read_csv(out / "seated" / "stage_squeeze.csv");
  const double squeezed_n = squeeze.rows.back()[squeeze.col("load_top_n")];
  const nlohmann::json seat = compress_stage(out / "seated");
  const double ucs_seated = seat["ucs_pa"].get<double>(), area = seat["stress_area_m2"].get<double>();
  MESSAGE("squeezed to " << squeezed_n / area << " Pa; seated loading starts at " << seat["initial_stress_pa"]
                         << " Pa, UCS " << ucs_seated << " Pa, E50 " << seat["e50_pa"] << " Pa");
  CHECK(squeezed_n / area > 0.3 * ucs_seated);  // without the seat the curve would start here
  CHECK(seat["initial_stress_pa"].get<double>() < 0.05 * ucs_seated);
  REQUIRE(seat["e50_pa"].is_number());
  const double eps50 = seat["strain_at_half_peak"].get<double>();
  CHECK(seat["e50_pa"].get<double>() == doctest::Approx(0.5 * ucs_seated / eps50));
  CHECK(eps50 > 0);
  CHECK(eps50 < seat["strain_at_peak"].get<double>());
  // The rows say the same within their spacing: the first row at or above half the peak is
  // not before the step where the stress first got there.
  const Csv sc = read_csv(out / "seated" / "stress_strain.csv");
  const std::size_t i_stress = sc.col("axial_stress_pa"), i_strain = sc.col("strain");
  std::size_t k = 0;
  while (k < sc.rows.size() && sc.rows[k][i_stress] < 0.5 * ucs_seated) ++k;
  REQUIRE(k < sc.rows.size());
  CHECK(eps50 <= sc.rows[k][i_strain] + 1e-12);
  // The sample's height follows the plate; its radius is the cut's (5 mm) plus a grain or so.
  CHECK(sc.rows.front()[sc.col("sample_height_m")] == doctest::Approx(seat["reference_height_m"].get<double>()).epsilon(0.01));
  CHECK(sc.rows.front()[sc.col("sample_radius_m")] > 4.5e-3);
  CHECK(sc.rows.front()[sc.col("sample_radius_m")] < 6.5e-3);
}

TEST_CASE("ucs: E50 and the initial stress from the rising curve of every step" * doctest::test_suite("unit")) {
  using softsand::app::LoadingRise;
  // Linear to 200 Pa at 2% (E = 1e4 Pa), with a dip on the way: E50 is the slope, read at the
  // first crossing of half the peak.
  LoadingRise r;
  for (int i = 0; i <= 20000; ++i) {
    const double e = 1e-6 * i;
    const double dip = (e > 0.004 && e < 0.005) ? -30.0 : 0.0;
    r.add(1e4 * e + dip + 1.0, e);
  }
  CHECK(r.initial_stress() == doctest::Approx(1.0));
  CHECK(r.strain_at(101.0) == doctest::Approx(0.01).epsilon(2e-3));
  CHECK(softsand::app::secant_modulus_e50(r, 201.0) == doctest::Approx(100.5 / 0.00995).epsilon(2e-3));
  CHECK(r.strain_at(1e6) == -1);  // never reached
  // The table is compact: about ln(200)/1e-3 points, not one per step.
  CHECK(r.stresses().size() < 5000);
  // A loading that starts preloaded (above 10% of its peak) has no E50.
  LoadingRise high;
  high.add(120, 0);
  high.add(1000, 0.01);
  CHECK(softsand::app::secant_modulus_e50(high, 1000) == -1);
}

TEST_CASE("ucs: post-peak measures of a stress-strain curve") {
  std::vector<double> e, s;
  // Brittle: rises linearly to 100 at 1%, then falls to 10 within 0.2% and stays there.
  for (int i = 0; i <= 400; ++i) {
    const double x = 1e-4 * i;
    e.push_back(x);
    s.push_back(x <= 0.01 ? 1e4 * x : std::max(10.0, 100 - 4.5e5 * (x - 0.01)));
  }
  softsand::app::PostPeak b = softsand::app::post_peak(e, s, 0.01);
  CHECK(b.peak == doctest::Approx(100));
  CHECK(b.strain_at_peak == doctest::Approx(0.01));
  CHECK(b.drop == doctest::Approx(0.9).epsilon(0.01));
  CHECK(b.strain_to_half > 0);
  CHECK(b.strain_to_half < 0.004);
  // Softening: loses 20% per 1% strain after the peak; half the peak 2.5% after it.
  for (std::size_t i = 0; i < e.size(); ++i) s[i] = e[i] <= 0.01 ? 1e4 * e[i] : 100 - 2e3 * (e[i] - 0.01);
  softsand::app::PostPeak f = softsand::app::post_peak(e, s, 0.01);
  CHECK(f.drop == doctest::Approx(0.2).epsilon(0.01));
  CHECK(f.strain_to_half == doctest::Approx(0.025 + 0.00125).epsilon(0.05));
  // Peak at the end of the curve: nothing measurable after it.
  for (std::size_t i = 0; i < e.size(); ++i) s[i] = 1e4 * e[i];
  softsand::app::PostPeak h = softsand::app::post_peak(e, s, 0.01);
  CHECK(h.drop == -1);
  CHECK(h.strain_to_half == -1);
}

// The highest scaled lateral force (the paper's 333 N, 65 kPa here) with the strongest cement:
// the static Hertz + SJKR equilibrium has overlaps up to ~55% of the smaller radius. With the
// old 40% watchdog this stopped every such run (exit 3) although nothing was unstable.
TEST_CASE("ucs: miniature sample cements at F_lat = 2.67 N, Ch = 5e5 Pa without a watchdog stop") {
  const fs::path out = fs::temp_directory_path() / "softsand_ucs_mini_highF";
  fs::remove_all(out);
  std::string cmd = "'";
  cmd.append(SOFTSAND_EXE).append("' run '").append(SOFTSAND_SOURCE);
  cmd.append("/tests/cases/ucs_mini.yaml' --set stages.0.walls.0.servo.force=2.67N --set stages.1.cohesion=5e5Pa");
  cmd.append(" --until-stage cement --out '").append(out.string()).append("' >/dev/null 2>&1");
  CHECK(std::system(cmd.c_str()) == 0);
  const Csv cement = read_csv(out / "stage_cement.csv");
  CHECK(cement.rows.back()[cement.col("load_pistons_n")] == doctest::Approx(8 * 2.67).epsilon(0.02));
}

TEST_CASE("ucs: the power-law fit, its 95% intervals and band" * doctest::test_suite("unit")) {
  using softsand::app::fit_power_law;
  std::vector<double> x, y;
  for (int i = 1; i <= 8; ++i) x.push_back(0.1 * i), y.push_back(0.01 * std::pow(0.1 * i, 3));
  const softsand::app::PowerLaw exact = fit_power_law(x, y);
  CHECK(exact.exponent == doctest::Approx(3));
  CHECK(exact.prefactor == doctest::Approx(0.01));
  CHECK(exact.exponent_hi() - exact.exponent_lo() == doctest::Approx(0).epsilon(1e-9));
  // Scatter of +-10% in y: the interval widens, holds the true exponent, and the band holds the
  // true line; slopes by hand: the residuals alternate, so their sd is known.
  for (std::size_t i = 0; i < y.size(); ++i) y[i] *= std::exp(i % 2 ? 0.1 : -0.1);
  const softsand::app::PowerLaw noisy = fit_power_law(x, y);
  CHECK(noisy.points == 8);
  CHECK(noisy.t95 == doctest::Approx(2.447));
  CHECK(noisy.exponent_lo() < 3);
  CHECK(noisy.exponent_hi() > 3);
  CHECK(noisy.exponent_hi() - noisy.exponent_lo() > 0.1);
  CHECK(noisy.prefactor_lo() < 0.01);
  CHECK(noisy.prefactor_hi() > 0.01);
  CHECK(noisy.band_lo(0.4) < 0.01 * std::pow(0.4, 3));
  CHECK(noisy.band_hi(0.4) > 0.01 * std::pow(0.4, 3));
  CHECK(softsand::app::student_t95(100) == doctest::Approx(1.98));
}
