#include "core/units.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

namespace softsand {
namespace {

struct Unit {
  std::string_view symbol;
  double factor;  // SI value of one unit
  Dimension dimension;
};

// Base symbols accepted after an optional SI prefix. Angles are dimensionless.
constexpr std::array<Unit, 12> kUnits{{
    {"m", 1.0, dim::length},
    {"g", 1e-3, dim::mass},
    {"s", 1.0, dim::time},
    {"N", 1.0, dim::force},
    {"Pa", 1.0, dim::pressure},
    {"J", 1.0, dim::energy},
    {"P", 0.1, dim::dynamic_viscosity},  // poise; 1 cP = 1 mPa s
    {"St", 1e-4, dim::kinematic_viscosity},  // stokes; 1 cSt = 1 mm^2/s
    {"Hz", 1.0, dim::none / dim::time},
    {"bar", 1e5, dim::pressure},
    {"rad", 1.0, dim::none},
    {"deg", std::numbers::pi / 180.0, dim::none},
}};

struct Prefix {
  std::string_view symbol;
  double factor;
};
constexpr std::array<Prefix, 9> kPrefixes{{
    {"G", 1e9}, {"M", 1e6}, {"k", 1e3}, {"c", 1e-2}, {"m", 1e-3},
    {"u", 1e-6}, {"\xC2\xB5", 1e-6}, {"n", 1e-9}, {"d", 1e-1},
}};

const Unit* find_base(std::string_view s) {
  for (const Unit& u : kUnits)
    if (u.symbol == s) return &u;
  return nullptr;
}

// One factor such as "mm", "s^-1", "m^3": scales value and dimension.
bool apply_factor(std::string_view token, int sign, double& factor, Dimension& d, std::string* error) {
  int exponent = 1;
  if (auto caret = token.find('^'); caret != std::string_view::npos) {
    std::string_view e = token.substr(caret + 1);
    auto [p, ec] = std::from_chars(e.data(), e.data() + e.size(), exponent);
    if (ec != std::errc{} || p != e.data() + e.size()) {
      if (error) *error = "bad exponent in '" + std::string(token) + "'";
      return false;
    }
    token = token.substr(0, caret);
  }
  if (token == "1") return true;  // as in "1/s"
  double scale = 1.0;
  const Unit* unit = find_base(token);
  if (!unit) {
    for (const Prefix& p : kPrefixes) {
      if (token.size() > p.symbol.size() && token.substr(0, p.symbol.size()) == p.symbol) {
        if (const Unit* u = find_base(token.substr(p.symbol.size()))) {
          unit = u;
          scale = p.factor;
          break;
        }
      }
    }
  }
  if (!unit) {
    if (error) *error = "unknown unit '" + std::string(token) + "'";
    return false;
  }
  const int power = sign * exponent;
  factor *= std::pow(scale * unit->factor, power);
  d = d * unit->dimension.pow(power);
  return true;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

}  // namespace

std::string describe(Dimension d) {
  struct Named {
    Dimension d;
    const char* name;
  };
  static const Named names[] = {
      {dim::none, "dimensionless number"},
      {dim::mass, "mass (kg)"},
      {dim::length, "length (m)"},
      {dim::time, "time (s)"},
      {dim::area, "area (m^2)"},
      {dim::volume, "volume (m^3)"},
      {dim::velocity, "velocity (m/s)"},
      {dim::acceleration, "acceleration (m/s^2)"},
      {dim::angular_velocity, "rate (1/s)"},
      {dim::force, "force (N)"},
      {dim::pressure, "pressure (Pa)"},
      {dim::energy, "energy or torque (J = N m)"},
      {dim::density, "density (kg/m^3)"},
      {dim::dynamic_viscosity, "dynamic viscosity (Pa s)"},
      {dim::kinematic_viscosity, "kinematic viscosity (m^2/s)"},
  };
  for (const Named& n : names)
    if (n.d == d) return n.name;
  std::ostringstream os;
  os << "quantity in kg^" << d.kg << " m^" << d.m << " s^" << d.s;
  return os.str();
}

std::optional<ParsedQuantity> parse_quantity(std::string_view text, std::string* error) {
  const std::string s = trim(text);
  double value = 0.0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec == std::errc::result_out_of_range) {
    if (error) *error = "the number in '" + s + "' overflows or underflows a double (magnitudes 2.2e-308 to 1.8e308)";
    return std::nullopt;
  }
  if (ec != std::errc{}) {
    if (error) *error = "'" + s + "' does not start with a number";
    return std::nullopt;
  }
  if (!std::isfinite(value)) {
    if (error) *error = "'" + s + "' is not a finite number";
    return std::nullopt;
  }
  std::string rest = trim(std::string_view(p, s.data() + s.size() - p));
  ParsedQuantity q{value, dim::none};
  if (rest.empty()) return q;

  // Factors separated by spaces, '*' or '.' multiply; everything after one '/' divides.
  double factor = 1.0;
  int sign = 1;
  std::string token;
  auto flush = [&]() {
    if (token.empty()) return true;
    bool ok = apply_factor(token, sign, factor, q.dimension, error);
    token.clear();
    return ok;
  };
  for (char c : rest) {
    if (c == ' ' || c == '*' || c == '.') {
      if (!flush()) return std::nullopt;
    } else if (c == '/') {
      if (!flush()) return std::nullopt;
      if (sign < 0) {
        if (error) *error = "more than one '/' in unit '" + rest + "'";
        return std::nullopt;
      }
      sign = -1;
    } else {
      token += c;
    }
  }
  if (!flush()) return std::nullopt;
  q.si_value = value * factor;
  return q;
}

}  // namespace softsand
