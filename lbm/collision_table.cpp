#include "lbm/collision_table.hpp"

#include <cmath>
#include <sstream>

namespace softsand::lbm {

AnyCollision make_collision(const CollisionParams& p) {
  if (!(p.tau > 0.5) || !std::isfinite(p.tau)) {
    std::ostringstream m;
    m << "LBM relaxation time tau = " << p.tau
      << " must be > 0.5 (the lattice viscosity (tau - 0.5)/3 would be <= 0); increase the"
         " viscosity or the time step, or refine dx less";
    throw InputError(m.str());
  }
  return collision_info(p.kind).make(p);
}

}  // namespace softsand::lbm
