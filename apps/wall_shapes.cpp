#include "apps/wall_shapes.hpp"

#include "apps/dem_case.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace softsand::app {
namespace {

Vec3 vec(const std::vector<double>& v) { return Vec3(v[0], v[1], v[2]); }

void read_flat(ConfigNode& g, WallSpec& s, bool rectangle) {
  s.point = vec(g.quantity_vector(rectangle ? "centre" : "point", 3, dim::length,
                                  rectangle ? "centre of the rectangle" : "a point of the plane"));
  s.normal = vec(g.quantity_vector("normal", 3, dim::none, "normal pointing towards the grains"));
  if (s.normal.norm() == 0) g.fail("normal", "the normal must not be zero");
  if (rectangle) {
    s.u_axis = vec(g.quantity_vector("u_axis", 3, dim::none, "first in-plane axis"));
    s.half_u = g.quantity("half_u", dim::length, Range::positive(), "half extent along u_axis");
    s.half_v = g.quantity("half_v", dim::length, Range::positive(), "half extent along normal x u_axis");
  }
}

// Cylinders and octagons: a centre on an axis along x, y or z, and an extent along it.
void read_axial(ConfigNode& g, WallSpec& s) {
  s.point = vec(g.quantity_vector("centre", 3, dim::length, {0, 0, 0}, "a point on the axis"));
  s.axis = read_axis(g, "axis", "z");
  s.from = g.quantity("from", dim::length, Range::any(), "start along the axis");
  s.to = g.quantity("to", dim::length, Range::any(), "end along the axis");
}

double no_face(const WallSpec&) { return 0.0; }

constexpr std::array<WallShapeKind, 4> kShapes{{
    {"plane", [](ConfigNode& g, WallSpec& s) { read_flat(g, s, false); },
     [](const WallSpec& s) { return std::vector<dem::Wall>{dem::Wall::plane(s.point, s.normal)}; }, no_face, true},
    {"rectangle", [](ConfigNode& g, WallSpec& s) { read_flat(g, s, true); },
     [](const WallSpec& s) {
       return std::vector<dem::Wall>{dem::Wall::rectangle(s.point, s.normal, s.u_axis, s.half_u, s.half_v)};
     },
     [](const WallSpec& s) { return 4 * s.half_u * s.half_v; }, false},
    {"cylinder",
     [](ConfigNode& g, WallSpec& s) {
       read_axial(g, s);
       s.radius = g.quantity("radius", dim::length, Range::positive(), "cylinder radius");
       s.inside = g.boolean("grains_inside", true, "grains inside the cylinder (true) or outside (false)");
     },
     [](const WallSpec& s) {
       Vec3 p = s.point;
       p[s.axis] = 0.0;
       return std::vector<dem::Wall>{dem::Wall::cylinder(p, Vec3::Unit(s.axis), s.radius, s.inside, s.from, s.to)};
     },
     no_face, false},
    {"octagon",
     [](ConfigNode& g, WallSpec& s) {
       read_axial(g, s);
       s.radius = g.quantity("inradius", dim::length, Range::positive(), "centre-to-face distance of the octagon");
       s.side_factor = g.number("side_factor", 1.0, Range::closed(0.5, 1.0),
                                "piston width relative to the octagon side (< 1 leaves gaps at the corners)");
     },
     [](const WallSpec& s) {
       Vec3 centre = s.point;
       centre[s.axis] = 0.5 * (s.from + s.to);
       return dem::octagon_pistons(centre, s.axis, s.radius, 0.5 * (s.to - s.from), s.side_factor);
     },
     // The face at the compacted size (about 2/3 of the initial inradius).
     [](const WallSpec& s) {
       return 2 * (2.0 / 3.0) * s.radius * std::tan(std::numbers::pi / 8) * s.side_factor * (s.to - s.from);
     },
     false},
}};

}  // namespace

std::span<const WallShapeKind> wall_shapes() { return kShapes; }

std::vector<std::string> wall_shape_names() {
  std::vector<std::string> names;
  for (const WallShapeKind& k : kShapes) names.emplace_back(k.name);
  return names;
}

}  // namespace softsand::app
