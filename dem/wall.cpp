#include "dem/wall.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace softsand::dem {

namespace {
Vec3 unit(const Vec3& n, const char* what) {
  const Real l = n.norm();
  if (!(l > 0) || !std::isfinite(l)) throw InputError(std::string("dem: wall ") + what + " must be a non-zero vector");
  return n / l;
}
Vec3 any_perpendicular(const Vec3& n) {
  const Vec3 t = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (t - t.dot(n) * n).normalized();
}
}  // namespace

Wall Wall::plane(const Vec3& point, const Vec3& normal) {
  Wall w;
  w.shape = WallShape::plane;
  w.origin = point;
  w.normal = unit(normal, "plane normal");
  w.u = any_perpendicular(w.normal);
  w.v = w.normal.cross(w.u);
  return w;
}

Wall Wall::rectangle(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, Real half_u, Real half_v) {
  if (!(half_u > 0 && half_v > 0)) throw InputError("dem: rectangle wall needs positive half-extents");
  Wall w;
  w.shape = WallShape::rectangle;
  w.origin = centre;
  w.normal = unit(normal, "rectangle normal");
  const Vec3 uu = u_axis - u_axis.dot(w.normal) * w.normal;
  w.u = unit(uu, "rectangle u axis (must not be parallel to the normal)");
  w.v = w.normal.cross(w.u);
  w.half_u = half_u;
  w.half_v = half_v;
  return w;
}

Wall Wall::cylinder(const Vec3& point_on_axis, const Vec3& axis, Real radius, bool particles_inside, Real axial_lo,
                    Real axial_hi) {
  if (!(radius > 0)) throw InputError("dem: cylinder wall radius must be > 0");
  Wall w;
  w.shape = WallShape::cylinder;
  w.origin = point_on_axis;
  w.normal = unit(axis, "cylinder axis");
  w.u = any_perpendicular(w.normal);
  w.v = w.normal.cross(w.u);
  w.radius = radius;
  w.inside = particles_inside;
  w.axial_lo = axial_lo;
  w.axial_hi = axial_hi;
  return w;
}

Wall& Wall::with_servo(const ServoParams& p) {
  if (shape == WallShape::cylinder) throw InputError("dem: a servo needs a plane or rectangle wall (moves along its normal)");
  if (!(p.target_force >= 0) || !(p.max_speed > 0) || !(p.gain > 0))
    throw InputError("dem: servo needs target_force >= 0, max_speed > 0 and gain > 0");
  motion = WallMotion::servo;
  servo = p;
  velocity.setZero();
  return *this;
}

void Wall::triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles,
                       int cylinder_segments) const {
  const int base = static_cast<int>(vertices.size());
  auto quad = [&](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const int k = static_cast<int>(vertices.size());
    vertices.insert(vertices.end(), {a, b, c, d});
    triangles.push_back({k, k + 1, k + 2});
    triangles.push_back({k, k + 2, k + 3});
  };
  switch (shape) {
    case WallShape::plane: {
      const Real h = display_half_size > 0 ? display_half_size : 1.0;
      quad(origin - h * u - h * v, origin + h * u - h * v, origin + h * u + h * v, origin - h * u + h * v);
      break;
    }
    case WallShape::rectangle:
      quad(origin - half_u * u - half_v * v, origin + half_u * u - half_v * v, origin + half_u * u + half_v * v,
           origin - half_u * u + half_v * v);
      break;
    case WallShape::cylinder: {
      const int n = std::max(3, cylinder_segments);
      for (int k = 0; k <= n; ++k) {
        const Real phi = 2 * std::numbers::pi * k / n;
        const Vec3 r = radius * (std::cos(phi) * u + std::sin(phi) * v);
        vertices.push_back(origin + r + axial_lo * normal);
        vertices.push_back(origin + r + axial_hi * normal);
      }
      for (int k = 0; k < n; ++k) {
        const int a = base + 2 * k;
        triangles.push_back({a, a + 2, a + 3});
        triangles.push_back({a, a + 3, a + 1});
      }
      break;
    }
  }
}

std::vector<Wall> octagon_pistons(const Vec3& centre, int axis, Real inradius, Real half_height, Real side_factor,
                                  Real angle) {
  if (axis < 0 || axis > 2) throw InputError("dem: octagon axis must be 0, 1 or 2");
  if (!(inradius > 0 && half_height > 0 && side_factor > 0))
    throw InputError("dem: octagon needs inradius > 0, half_height > 0, side_factor > 0");
  const Vec3 ax = Vec3::Unit(axis);
  const Vec3 e1 = Vec3::Unit((axis + 1) % 3), e2 = Vec3::Unit((axis + 2) % 3);
  const Real half_side = side_factor * inradius * std::tan(std::numbers::pi / 8);
  std::vector<Wall> out;
  for (int k = 0; k < 8; ++k) {
    const Real phi = angle + k * std::numbers::pi / 4;
    const Vec3 out_dir = std::cos(phi) * e1 + std::sin(phi) * e2;
    Wall w = Wall::rectangle(centre + inradius * out_dir, -out_dir, ax, half_height, half_side);
    w.name = "piston" + std::to_string(k);
    out.push_back(w);
  }
  return out;
}

}  // namespace softsand::dem
