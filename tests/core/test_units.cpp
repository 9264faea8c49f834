// Unit parsing and dimension checks.
#include "core/units.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

using namespace softsand;

namespace {
ParsedQuantity parse(const char* s) {
  std::string err;
  auto q = parse_quantity(s, &err);
  REQUIRE_MESSAGE(q.has_value(), err);
  return *q;
}
}  // namespace

TEST_CASE("units: SI prefixes and compound units") {
  CHECK(parse("1.5 mm").si_value == doctest::Approx(1.5e-3));
  CHECK(parse("1.5 mm").dimension == dim::length);
  CHECK(parse("2.5 mm/s").si_value == doctest::Approx(2.5e-3));
  CHECK(parse("2.5 mm/s").dimension == dim::velocity);
  CHECK(parse("0.1 cP").si_value == doctest::Approx(1e-4));
  CHECK(parse("0.1 cP").dimension == dim::dynamic_viscosity);
  CHECK(parse("30 N").dimension == dim::force);
  CHECK(parse("3e5 Pa").si_value == doctest::Approx(3e5));
  CHECK(parse("2650 kg/m^3").si_value == doctest::Approx(2650));
  CHECK(parse("2650 kg/m^3").dimension == dim::density);
  CHECK(parse("10 GPa").si_value == doctest::Approx(1e10));
  CHECK(parse("9.81 m/s^2").dimension == dim::acceleration);
  CHECK(parse("1 m s^-1").dimension == dim::velocity);
  CHECK(parse("1e-6 m^2/s").dimension == dim::kinematic_viscosity);
  CHECK(parse("1 mPa.s").si_value == doctest::Approx(1e-3));
  CHECK(parse("100 1/s").dimension == dim::angular_velocity);
  CHECK(parse("4 us").si_value == doctest::Approx(4e-6));
  CHECK(parse("2 ms").si_value == doctest::Approx(2e-3));
  CHECK(parse("42").dimension == dim::none);
}

TEST_CASE("units: malformed input is refused with a reason") {
  std::string err;
  CHECK_FALSE(parse_quantity("abc", &err));
  CHECK(err.find("number") != std::string::npos);
  CHECK_FALSE(parse_quantity("3 furlongs", &err));
  CHECK(err.find("furlongs") != std::string::npos);
  CHECK_FALSE(parse_quantity("3 m/s/s", &err));
  CHECK_FALSE(parse_quantity("3 m^x", &err));
}

TEST_CASE("units: dimension names are readable") {
  CHECK(describe(dim::pressure) == "pressure (Pa)");
  CHECK(describe(dim::length) == "length (m)");
}

TEST_CASE("units: a number beyond a double says it overflows, not that it is missing") {
  std::string err;
  CHECK_FALSE(parse_quantity("1e400 Pa", &err));
  CHECK(err.find("overflows") != std::string::npos);
  CHECK_FALSE(parse_quantity("-1e400", &err));
  CHECK(err.find("overflows") != std::string::npos);
}
