#pragma once
// Measurements on a DemSystem (after at least one force evaluation). All sums run in a
// fixed order (deterministic_sum), so the numbers do not depend on the thread count.
//
// * Particle stress, the paper's Eq. (4): S^i_ab = -1/(2 V^i) sum_c r^ic_a f^ic_b, r^ic from
//   the centre of i to the centre of c, f^ic the contact force on i (normal + tangential),
//   over particle-particle contacts whose net normal force (Hertz + damping + cohesion) is
//   repulsive. Positive = compressive. Sigma = mean over all particles of trace(S^i) (the
//   paper's definition; the mean pressure is Sigma/3).
// * Coordination: contacts (overlap > 0) with other particles; wall contacts only if asked.
//   mean_coordination() reports both the mean over all particles (the default, used for
//   Phi_c = z_c phi as in the paper) and the mean over non-rattlers (particles with at
//   least `rattler_threshold` = 2 contacts).
// * Packing fraction in a region: spheres entirely inside count fully, entirely outside not
//   at all; spheres cut by the region boundary are sampled on a fixed lattice of 4,169 points
//   in the sphere (error ~ 1e-3 of a cut sphere's volume), deterministic.
// * Static criterion: total kinetic energy (translational + rotational) below a threshold
//   and, optionally, every speed below a threshold.
#include "core/types.hpp"
#include "dem/region.hpp"

#include <vector>

namespace softsand::dem {

class DemSystem;

// Smallest and mean radius of the particles (0, 0 when there are none).
struct RadiusStats {
  Real min = 0, mean = 0;
};
RadiusStats radius_stats(const std::vector<Real>& radius);

struct KineticEnergy {
  Real translational = 0;  // J
  Real rotational = 0;     // J
  Real total() const { return translational + rotational; }
};
KineticEnergy kinetic_energy(const DemSystem& s);
// Elastic energy of the normal springs of the system's contact law, pairs and walls (J):
// Hertz (8/15) Y* sqrt(R*) delta^(5/2), linear kn delta^2 / 2 (the normal slot's energy()).
Real elastic_energy(const DemSystem& s);
Real max_speed(const DemSystem& s);

std::vector<int> coordination_numbers(const DemSystem& s, bool include_walls = false);
struct CoordinationStats {
  Real mean_all = 0;            // mean over all particles (default z_c)
  Real mean_non_rattlers = 0;   // mean over particles with >= threshold contacts
  Index rattlers = 0;           // particles with fewer than threshold contacts
  Index contacts = 0;           // particle-particle contacts
};
CoordinationStats mean_coordination(const DemSystem& s, int rattler_threshold = 2, bool include_walls = false);

std::vector<Mat3> particle_stress(const DemSystem& s);
// Sigma: mean over particles of trace(S^i), Pa.
Real mean_stress_trace(const DemSystem& s);

Real packing_fraction(const DemSystem& s, const Region& region);

struct StaticCriterion {
  Real max_kinetic_energy = 0;  // J, total; the run is static below it
  Real max_speed = 0;           // m/s; 0: not checked
};
bool is_static(const DemSystem& s, const StaticCriterion& c);

}  // namespace softsand::dem
