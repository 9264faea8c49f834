#pragma once
// The case-file words the physics libraries leave out. dem/ and lbm/ report what is wrong
// in their own terms, with a structured hint where one helps (lbm's suggested operator
// kinds); the program adds the key of the case file that acts on it.
#include <string>
#include <vector>

#include "core/error.hpp"
#include "dem/dem_system.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/solver.hpp"

namespace softsand::app {

// lbm::OperatorWords for a case file: "collision: trt or regularized".
inline std::string collision_key_words(const std::vector<lbm::CollisionKind>& kinds) {
  std::string s = "collision: ";
  for (std::size_t i = 0; i < kinds.size(); ++i) s += std::string(i ? " or " : "") + lbm::to_string(kinds[i]);
  return s;
}

// In a catch block: rethrows the library's watchdog errors with the case-file words added,
// anything else unchanged.
[[noreturn]] inline void rethrow_in_case_words() {
  try {
    throw;
  } catch (const dem::WatchdogError& e) {
    throw InstabilityError(std::string(e.what()) +
                           " `softsand check` prints that limit for this case (time.dt; time.safety scales "
                           "the automatic step).");
  } catch (const lbm::WatchdogError& e) {
    if (!e.report().suggested_collision) throw;
    throw InstabilityError(std::string(e.what()) + " (in the case file: " +
                           collision_key_words({*e.report().suggested_collision}) + ")");
  }
}

}  // namespace softsand::app
