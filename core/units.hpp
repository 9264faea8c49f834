#pragma once
// Physical dimensions and unit parsing for case files. A quantity is written as an SI
// number (`0.0015`) or as a string with a unit (`1.5 mm`, `2.5 mm/s`, `0.1 cP`,
// `2650 kg/m^3`). The unit's dimension is checked against what the key expects.
#include <optional>
#include <string>
#include <string_view>

namespace softsand {

// Exponents of kilogram, metre and second (all quantities of softsand need only these).
struct Dimension {
  int kg = 0, m = 0, s = 0;
  constexpr bool operator==(const Dimension&) const = default;
  constexpr Dimension operator*(Dimension o) const { return {kg + o.kg, m + o.m, s + o.s}; }
  constexpr Dimension operator/(Dimension o) const { return {kg - o.kg, m - o.m, s - o.s}; }
  constexpr Dimension pow(int p) const { return {kg * p, m * p, s * p}; }
};

namespace dim {
inline constexpr Dimension none{0, 0, 0};
inline constexpr Dimension mass{1, 0, 0};
inline constexpr Dimension length{0, 1, 0};
inline constexpr Dimension time{0, 0, 1};
inline constexpr Dimension area = length.pow(2);
inline constexpr Dimension volume = length.pow(3);
inline constexpr Dimension velocity = length / time;
inline constexpr Dimension acceleration = velocity / time;
inline constexpr Dimension angular_velocity = none / time;
inline constexpr Dimension force = mass * acceleration;
inline constexpr Dimension pressure = force / area;
inline constexpr Dimension energy = force * length;
inline constexpr Dimension density = mass / volume;
inline constexpr Dimension dynamic_viscosity = pressure * time;
inline constexpr Dimension kinematic_viscosity = area / time;
inline constexpr Dimension torque = force * length;
}  // namespace dim

// Human-readable name of a dimension, e.g. "pressure (Pa)".
std::string describe(Dimension d);

struct ParsedQuantity {
  double si_value;
  Dimension dimension;
};

// Parses "1.5 mm", "3e5 Pa", "2650 kg/m^3", "0.1 cP", "2.5 mm/s", "1 m s^-1" or a plain
// number (dimensionless as written; the caller decides whether a bare number means SI).
// Returns nullopt and fills `error` on failure.
std::optional<ParsedQuantity> parse_quantity(std::string_view text, std::string* error);

}  // namespace softsand
