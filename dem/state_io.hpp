#pragma once
// The DEM state in a checkpoint: every field of DemState as a named flat array under a
// prefix, so that a restored run continues bit for bit. Used by the stage runner (apps/)
// and the coupled system (coupling/).
#include "core/checkpoint.hpp"
#include "dem/dem_system.hpp"

#include <string>

namespace softsand::dem {

void put_dem_state(Checkpoint& cp, const std::string& prefix, const DemState& s);
DemState get_dem_state(const Checkpoint& cp, const std::string& prefix);

}  // namespace softsand::dem
