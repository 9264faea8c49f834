// Case-file errors: each kind of bad input is refused with file, line, key path and reason.
#include "core/config.hpp"
#include "core/error.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace softsand;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  // One folder per process: ctest runs the test cases of this file in parallel processes.
  const auto dir = std::filesystem::temp_directory_path() / ("softsand_test_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

struct Material {
  double density, young, poisson, friction;
};

Material read_material(ConfigNode root) {
  ConfigNode m = root.child("material", "grain material");
  Material out{};
  out.density = m.quantity("density", dim::density, Range::positive(), "grain density");
  out.young = m.quantity("young", dim::pressure, Range::positive(), "Young's modulus");
  out.poisson = m.number("poisson", 0.25, Range::open(-1.0, 0.5), "Poisson ratio");
  out.friction = m.number("friction", 0.5, Range::non_negative(), "Coulomb friction coefficient");
  m.finish();
  root.finish();
  return out;
}

// Loads and reads; returns the InputError message ("" when accepted).
std::string error_of(const std::string& text, std::vector<std::string> overrides = {}) {
  const std::string f = write_temp("case.yaml", text);
  try {
    CaseFile c = CaseFile::load(f, overrides);
    read_material(c.root());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("config: a valid file with units is read") {
  const std::string f = write_temp("ok.yaml", "material:\n  density: 2650 kg/m^3\n  young: 1e7\n  poisson: 0.15\n");
  CaseFile c = CaseFile::load(f);
  Material m = read_material(c.root());
  CHECK(m.density == 2650);
  CHECK(m.young == 1e7);
  CHECK(m.poisson == 0.15);
  CHECK(m.friction == 0.5);  // default filled in
}

TEST_CASE("config: unknown key names the nearest valid one, with line and column") {
  const std::string e = error_of("material:\n  density: 2650\n  yung: 1e7\n  young: 1e7\n");
  CHECK(contains(e, "case.yaml:3:"));
  CHECK(contains(e, "material.yung"));
  CHECK(contains(e, "did you mean 'young'"));
}

TEST_CASE("config: missing required key") {
  const std::string e = error_of("material:\n  density: 2650\n");
  CHECK(contains(e, "material.young"));
  CHECK(contains(e, "missing required key"));
}

TEST_CASE("config: wrong type") {
  const std::string e = error_of("material:\n  density: [1, 2]\n  young: 1e7\n");
  CHECK(contains(e, "case.yaml:2:"));
  CHECK(contains(e, "material.density"));
  CHECK(contains(e, "expected a density"));
}

TEST_CASE("config: value out of physical range") {
  CHECK(contains(error_of("material:\n  density: -5\n  young: 1e7\n"), "outside the valid range"));
  CHECK(contains(error_of("material:\n  density: 1\n  young: 1e7\n  poisson: 0.5\n"), "material.poisson"));
  CHECK(contains(error_of("material:\n  density: 1\n  young: 1e7\n  friction: -0.1\n"), "outside the valid range"));
}

TEST_CASE("config: a unit of the wrong dimension is refused") {
  const std::string e = error_of("material:\n  density: 2650\n  young: 3 mm\n");
  CHECK(contains(e, "case.yaml:3:"));
  CHECK(contains(e, "expected a pressure (Pa)"));
  CHECK(contains(e, "length"));
}

TEST_CASE("config: unknown unit") {
  CHECK(contains(error_of("material:\n  density: 2650\n  young: 3 zorks\n"), "unknown unit 'zorks'"));
}

TEST_CASE("config: YAML syntax error gives the line") {
  const std::string e = error_of("material:\n  density: [2650\n  young: 1\n");
  CHECK(contains(e, "YAML syntax error"));
  CHECK(contains(e, "case.yaml:"));
}

TEST_CASE("config: empty, binary and missing files") {
  CHECK(contains(error_of(""), "empty"));
  CHECK(contains(error_of("  \n\n"), "empty"));
  CHECK(contains(error_of(std::string("\x7f" "ELF\x02\x01\x01\0\0\0", 10)), "not a text file"));
  try {
    CaseFile::load("/nonexistent/case.yaml");
    FAIL("missing file was accepted");
  } catch (const InputError& e) {
    CHECK(contains(e.what(), "/nonexistent/case.yaml"));
  }
}

TEST_CASE("config: top level must be a mapping, duplicate keys are refused") {
  CHECK(contains(error_of("- 1\n- 2\n"), "must be a mapping"));
  CHECK(contains(error_of("material:\n  density: 1\n  density: 2\n  young: 1\n"), "given twice"));
}

TEST_CASE("config: --set overrides a value and errors point at the override") {
  const std::string f = write_temp("ok2.yaml", "material:\n  density: 2650\n  young: 1e7\n");
  CaseFile c = CaseFile::load(f, {"material.young=2 MPa"});
  CHECK(read_material(c.root()).young == 2e6);
  const std::string e = error_of("material:\n  density: 2650\n  young: 1e7\n", {"material.poisson=0.7"});
  CHECK(contains(e, "--set material.poisson"));
  CHECK(contains(error_of("material:\n  density: 1\n  young: 1\n", {"material.young"}), "expected path.to.key=value"));
}

TEST_CASE("config: the resolved case round-trips to the same values") {
  const std::string f = write_temp("rt.yaml", "material:\n  density: 2650 kg/m^3\n  young: 0.1 GPa\n");
  CaseFile c = CaseFile::load(f);
  const Material a = read_material(c.root());
  const std::string f2 = write_temp("rt_resolved.yaml", c.resolved_yaml());
  CaseFile c2 = CaseFile::load(f2);
  const Material b = read_material(c2.root());
  CHECK(a.density == b.density);
  CHECK(a.young == b.young);
  CHECK(a.poisson == b.poisson);
  CHECK(a.friction == b.friction);
  CHECK(c2.resolved_yaml() == c.resolved_yaml());
}

TEST_CASE("config: choices suggest the nearest option") {
  const std::string f = write_temp("ch.yaml", "operator: trt2\n");
  CaseFile c = CaseFile::load(f);
  ConfigNode r = c.root();
  try {
    r.choice("operator", {"bgk", "trt", "regularized"}, "trt", "collision operator");
    FAIL("bad choice accepted");
  } catch (const InputError& e) {
    CHECK(contains(e.what(), "did you mean 'trt'"));
  }
}

TEST_CASE("config: names are single path components of safe characters") {
  CHECK(is_safe_name("ucs_small-2.b"));
  CHECK(!is_safe_name(""));
  CHECK(!is_safe_name("../x"));
  CHECK(!is_safe_name("a/b"));
  CHECK(!is_safe_name(".hidden"));
  CHECK(!is_safe_name("-rf"));
  CHECK(!is_safe_name("a\nb"));
  CHECK(!is_safe_name("a b"));
  CHECK(is_safe_name(std::string(kMaxNameLength, 'a')));
  CHECK(!is_safe_name(std::string(kMaxNameLength + 1, 'a')));
  const std::string f = write_temp("names.yaml", "name: ../../x\n");
  CaseFile c = CaseFile::load(f);
  ConfigNode r = c.root();
  try {
    r.name("name", "case", "case name");
    FAIL("an unsafe name was accepted");
  } catch (const InputError& e) {
    CHECK(contains(e.what(), "names.yaml:1:7: name:"));
    CHECK(contains(e.what(), "not a valid name"));
  }
}

TEST_CASE("config: --set refuses an empty value and empty key components") {
  const std::string text = "material:\n  density: 2650\n  young: 1e7\n";
  CHECK(contains(error_of(text, {"material.young="}), "the value is empty"));
  CHECK(contains(error_of(text, {"material.young=  "}), "the value is empty"));
  CHECK(contains(error_of(text, {"material.young.=3"}), "empty component"));
  CHECK(contains(error_of(text, {"material..young=3"}), "empty component"));
}

TEST_CASE("config: a number a double cannot hold says so") {
  CHECK(contains(error_of("material:\n  density: 1e400\n  young: 1e7\n"), "overflows"));
  CHECK(contains(error_of("material:\n  density: 2650\n  young: -1e400 Pa\n"), "overflows"));
  CHECK(contains(error_of("material:\n  density: 1e-400\n  young: 1e7\n"), "material.density"));
}

TEST_CASE("config: case files that are directories or devices, or too large, are refused") {
  const auto dir = std::filesystem::path(write_temp("d_probe.yaml", "x: 1\n")).parent_path() / "a_dir.yaml";
  std::filesystem::create_directories(dir);
  CHECK_THROWS_WITH_AS(CaseFile::load(dir.string()), doctest::Contains("is a directory"), InputError);
  CHECK_THROWS_WITH_AS(CaseFile::load("/dev/zero"), doctest::Contains("not a regular file"), InputError);
  const std::string big = write_temp("big.yaml", "");
  std::filesystem::resize_file(big, kMaxCaseFileBytes + 1);  // sparse: no disk used
  CHECK_THROWS_WITH_AS(CaseFile::load(big), doctest::Contains("above the limit"), InputError);
}

TEST_CASE("config: input files are relative to the case file and must exist") {
  const std::string grains = write_temp("grains.csv", "id,type,x,y,z,radius\n");
  const std::string f = write_temp("files.yaml", "file: grains.csv\nmissing: nope.csv\n");
  CaseFile c = CaseFile::load(f);
  ConfigNode r = c.root();
  CHECK(r.input_file("file", 1 << 20, "grains") == std::filesystem::path(grains).lexically_normal().string());
  try {
    r.input_file("missing", 1 << 20, "grains");
    FAIL("a missing file was accepted");
  } catch (const InputError& e) {
    CHECK(contains(e.what(), "files.yaml:2:"));
    CHECK(contains(e.what(), "missing:"));
    CHECK(contains(e.what(), "no such file"));
  }
}

TEST_CASE("config: an index range is documented by its rule, not one case's figure") {
  const std::string f = write_temp("idx.yaml", "material: 0\n");
  CaseFile c = CaseFile::load(f, {}, "index_test");
  ConfigNode r = c.root();
  CHECK(r.index("material", 0, 1, "materials", "material type") == 0);
  CHECK(contains(key_reference_markdown(), "| `material` | integer | 0 | [0, number of materials - 1] |"));
  CHECK_THROWS_AS(r.index("material", 0, 0, "materials", "material type"), InputError);
}
