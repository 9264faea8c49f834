// `softsand export`: a checkpoint's grains through a LIGGGHTS data file and back are the same
// bits (ids, types, radii, positions, velocities, angular velocities), its plates' heights
// are the checkpoint's, and earlier files and a checkpoint of another case are refused.
#include "core/checkpoint.hpp"
#include "dem/particle_io.hpp"
#include "dem/state_io.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt): end-to-end runs of the softsand program.
TEST_SUITE_BEGIN("apps");

#include "cli_test_util.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>
#include <string>

namespace fs = std::filesystem;
using softsand::Checkpoint;
using softsand::test::has;
using softsand::test::quote;
using softsand::test::slurp;

namespace {

softsand::test::Result run(const std::string& args, const std::string& env = "") {
  return softsand::test::run_program(SOFTSAND_EXE, args, env);
}

const fs::path kSrc = SOFTSAND_SOURCE;
const std::string kMini = quote((kSrc / "tests" / "cases" / "ucs_mini.yaml").string());

// The value of `variable wall_<name> equal <value>` in a walls file (NaN when absent).
double wall_variable(const std::string& text, const std::string& name) {
  const std::string key = "variable wall_" + name + " equal ";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

}  // namespace

TEST_CASE("export: a checkpoint's grains round-trip bit for bit through the LIGGGHTS data file") {
  const fs::path dir = softsand::test::scratch("softsand_export_", "roundtrip");
  // Grains in motion (velocities and spins not zero): interrupted during compaction.
  const auto made = run("run " + kMini + " --threads 2 --out " + quote((dir / "run").string()),
                        "SOFTSAND_TEST_INTERRUPT_AT=compact:5000");
  REQUIRE_MESSAGE(made.code == 130, made.output);
  const fs::path ck = dir / "run" / "checkpoint_interrupted.h5";
  REQUIRE(fs::exists(ck));
  const fs::path data = dir / "out" / "mini.data", walls = dir / "out" / "mini.walls.in";
  const std::string cmd = "export " + kMini + " --restart " + quote(ck.string()) + " --out " + quote(data.string());
  const auto r = run(cmd);
  REQUIRE_MESSAGE(r.code == 0, r.output);
  REQUIRE(fs::exists(data));
  REQUIRE(fs::exists(walls));

  const softsand::dem::DemState s = softsand::dem::get_dem_state(Checkpoint::load(ck), "dem.");
  const softsand::dem::LiggghtsData d = softsand::dem::read_liggghts_data(data.string());
  REQUIRE(d.atoms.size() == s.id.size());
  REQUIRE(s.id.size() == 400);
  std::map<softsand::Index, const softsand::dem::ParticleRecord*> by_id;
  for (const auto& a : d.atoms) by_id[a.id] = &a;
  REQUIRE(by_id.size() == s.id.size());
  std::size_t same = 0, moving = 0;
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    const auto it = by_id.find(s.id[i]);
    REQUIRE(it != by_id.end());
    const softsand::dem::ParticleRecord& a = *it->second;
    bool equal = a.type == s.type[i] && a.radius == s.radius[i] && a.density == 2650.0;
    for (int k = 0; k < 3; ++k)
      equal = equal && a.x[k] == s.x[3 * i + k] && a.v[k] == s.v[3 * i + k] && a.omega[k] == s.omega[3 * i + k];
    same += equal ? 1 : 0;
    moving += (a.v.norm() > 0 && a.omega.norm() > 0) ? 1 : 0;
  }
  CHECK(same == s.id.size());
  CHECK(moving > s.id.size() / 4);  // the check above compared motion, not only zeros (180 of 400 move)

  // The plates: bottom and top are planes across z; the pistons are not flat single walls.
  const std::string w = slurp(walls);
  std::map<softsand::Index, double> wall_z;
  for (std::size_t k = 0; k < s.wall_ids.size(); ++k) wall_z[s.wall_ids[k]] = s.wall_origin[3 * k + 2];
  CHECK(wall_variable(w, "bottom") == wall_z.at(0));
  CHECK(wall_variable(w, "top") == wall_z.at(1));
  CHECK(wall_variable(w, "top") == doctest::Approx(0.008).epsilon(0.05));
  CHECK(std::isnan(wall_variable(w, "pistons")));
  CHECK(has(w, "# wall pistons (id 2): rectangle"));

  // A loading of the exported grains (no stage cuts them): the stress area is the grains' own
  // cross-section, so the axial stress is the plate's force over it, not 0.
  {
    std::ofstream c(dir / "out" / "load.yaml");
    c << "name: load\nmaterials:\n  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, "
         "restitution: 0.055}\n"
      << "domain: {lo: [-10 mm, -10 mm, -2 mm], hi: [10 mm, 10 mm, 12 mm], periodic: {x: false, y: false, z: false}}\n"
      << "particles: {file: mini.data}\nwalls:\n  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
      << "  - {name: top, plane: {point: [0, 0, " << wall_variable(w, "top") << "], normal: [0, 0, -1]}}\n"
      << "time: {mode: auto}\nstages:\n  - name: compress\n    strain_wall: top\n    walls:\n      - {wall: top, velocity: [0, 0, -10 mm/s]}\n"
      << "    until: {strain: 0.01}\n    checkpoint: false\n";
  }
  const auto load = run("run " + quote((dir / "out" / "load.yaml").string()) + " --threads 2 --out " +
                        quote((dir / "load").string()));
  REQUIRE_MESSAGE(load.code == 0, load.output);
  const nlohmann::json st = nlohmann::json::parse(slurp(dir / "load" / "summary.json"))["stages"][0];
  CHECK(st["stress_area_from"] == "sample radius");
  const double area = st["stress_area_m2"];
  // Interrupted in its compaction, the mini's loose pack is still ~10 mm across (radius).
  CHECK(area > 3.14159 * 0.004 * 0.004);
  CHECK(area < 3.14159 * 0.012 * 0.012);
  const std::string curve = slurp(dir / "load" / "stress_strain.csv");
  const std::size_t last = curve.rfind('\n', curve.size() - 2) + 1;
  double t = 0, strain = 0, stress = 0, force = 0;
  REQUIRE(std::sscanf(curve.c_str() + last, "%lf,%lf,%lf,%lf", &t, &strain, &stress, &force) == 4);
  CHECK(std::abs(force) > 0);  // the loose grains touch the plate
  CHECK(stress == doctest::Approx(force / area).epsilon(1e-8));  // the CSV's 10 digits

  // Earlier output is never overwritten without --overwrite.
  const std::string before = slurp(data);
  const auto again = run(cmd);
  CHECK(again.code == 2);
  CHECK(has(again.output, "exists; give --overwrite"));
  CHECK(slurp(data) == before);
  CHECK(run(cmd + " --overwrite").code == 0);
  CHECK(slurp(data) == before);  // the same state gives the same file

  // A checkpoint made by another case (here: a changed key) is refused, naming the key.
  const auto other = run("export " + kMini + " --set seed=4 --restart " + quote(ck.string()) + " --out " +
                         quote((dir / "other.data").string()));
  CHECK(other.code == 2);
  CHECK(has(other.output, "seed"));
  CHECK_FALSE(fs::exists(dir / "other.data"));
  // Bad command lines: no checkpoint, an --out that is not a .data file.
  CHECK(run("export " + kMini + " --out " + quote((dir / "x.data").string())).code == 2);
  CHECK(run("export " + kMini + " --restart " + quote(ck.string()) + " --out " + quote((dir / "x.txt").string()))
            .code == 2);
  fs::remove_all(dir);
}

TEST_SUITE_END();
