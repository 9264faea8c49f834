#pragma once
// A region of space named in a case file (box, cylinder, octagonal prism), shared by the
// grain insertion, cuts and fluid boundaries.
#include "core/config.hpp"
#include "core/types.hpp"
#include "dem/region.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace softsand::app {

struct RegionSpec {
  using Kind = dem::Region::Kind;
  Kind kind = Kind::box;  // parsed once from the key: box, cylinder, octagon (octagonal_prism)
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // box
  Vec3 centre = Vec3::Zero();
  int axis = 2;
  double radius = 0;        // cylinder radius / octagon inradius
  double from = 0, to = 0;  // extent along the axis
  dem::Region build() const;
};

// Reads `key: {box|cylinder|octagon: {...}}` under parent.
RegionSpec read_region(ConfigNode& parent, std::string_view key, std::string_view doc);
// The same for an optional region (absent: nullopt).
std::optional<RegionSpec> read_optional_region(ConfigNode& parent, std::string_view key, std::string_view doc);

}  // namespace softsand::app
