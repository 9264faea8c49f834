#pragma once
// Output hooks for the VTK writer in core/: per-particle arrays and wall surfaces as
// triangles. Plain arrays, no VTK types.
#include "core/types.hpp"

#include <array>
#include <vector>

namespace softsand::dem {

class DemSystem;

struct ParticleFields {
  std::vector<Index> id;
  std::vector<int> type;
  std::vector<Real> radius;                   // m
  std::vector<Vec3> position, velocity, omega, force, torque;  // m, m/s, rad/s, N, N m
  std::vector<int> coordination;              // particle-particle contacts
  std::vector<Mat3> stress;                   // Eq. (4), Pa (see measure.hpp)
};
ParticleFields particle_fields(const DemSystem& s, bool with_stress = true);

struct WallMesh {
  std::vector<Vec3> vertices;                 // m
  std::vector<std::array<int, 3>> triangles;  // vertex indices
  std::vector<Index> wall_id;                 // per triangle
  std::vector<int> fluid_transparent;         // per triangle (0/1)
};
// Planes are drawn as squares of the wall's display_half_size (default: the domain's size).
WallMesh wall_mesh(const DemSystem& s, int cylinder_segments = 48);

}  // namespace softsand::dem
