#include "dem/fields.hpp"

#include "dem/dem_system.hpp"
#include "dem/measure.hpp"

namespace softsand::dem {

ParticleFields particle_fields(const DemSystem& s, bool with_stress) {
  const ParticleStore& p = s.particles();
  ParticleFields f;
  f.id = p.id;
  f.type.assign(p.type.begin(), p.type.end());
  f.radius = p.radius;
  f.position = p.x;
  f.velocity = p.v;
  f.omega = p.omega;
  f.force = p.f;
  f.torque = p.torque;
  f.coordination = coordination_numbers(s);
  if (with_stress) f.stress = particle_stress(s);
  return f;
}

WallMesh wall_mesh(const DemSystem& s, int cylinder_segments) {
  WallMesh m;
  for (const Wall& w0 : s.walls()) {
    Wall w = w0;
    if (w.shape == WallShape::plane && !(w.display_half_size > 0)) w.display_half_size = 0.5 * s.domain().length().maxCoeff();
    const std::size_t t0 = m.triangles.size();
    w.triangulate(m.vertices, m.triangles, cylinder_segments);
    for (std::size_t t = t0; t < m.triangles.size(); ++t) {
      m.wall_id.push_back(w.id);
      m.fluid_transparent.push_back(w.fluid_transparent ? 1 : 0);
    }
  }
  return m;
}

}  // namespace softsand::dem
