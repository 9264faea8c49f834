#pragma once
// Walls: infinite planes, finite rectangles (e.g. pistons) and cylinders, each with a
// motion law: fixed, constant velocity, or a force-controlled servo along its normal (as
// LIGGGHTS' fix mesh/surface/stress/servo, proportional control with a speed limit).
//
// Contact with a wall uses the particle-particle law with R* = Ri and m* = mi (LIGGGHTS'
// is_wall branch) and the pair coefficients of (particle type, wall material type);
// cohesion with a wall uses the particle-wall cohesion table and A = pi (Ri^2 - r^2).
//
// Sign conventions. A plane or rectangle's `normal` points towards the particles (into
// the sample). `force` is the force the particles exert ON the wall (N), `torque` its
// moment about the wall's origin (N m). A servo compares its target with the compressive
// load F = -force.normal (> 0 when particles push the wall back) and moves along +normal
// with speed clamp(g (target - F), -max_speed, max_speed), g = min(gain, gain limit below).
//
// The servo's stability limit. The load answers the wall's step at once through its
// contacts: dF = K dx + Gamma dv, K and Gamma the summed normal tangent stiffness and
// dashpot of the wall's contacts. With v(n+1) = g (target - F(n)) the speeds obey
// v(n+1) - v(n) = -g K dt v(n) - g Gamma (v(n) - v(n-1)), stable only for g Gamma < 1 and
// g K dt < 2 (1 - g Gamma). Above it the wall chatters between +-max_speed, one step each
// way, and stands still off its target (a 2 mN seating load at max_speed 0.01 m/s asks for
// g = 5 m/s/N against Gamma ~ 1 N s/m). The gain is therefore capped at
// 1 / (2 (Gamma + K dt)), which keeps both conditions with a factor of two.
#include "core/error.hpp"
#include "core/types.hpp"

#include <Eigen/Geometry>  // cross products

#include <algorithm>
#include <array>
#include <string>
#include <vector>

namespace softsand::dem {

enum class WallShape { plane, rectangle, cylinder };
enum class WallMotion { fixed, velocity, servo };

struct ServoParams {
  Real target_force = 0;  // N, compressive load to hold (>= 0)
  Real max_speed = 0;     // m/s, > 0
  Real gain = 0;          // (m/s)/N, > 0
};

// Closest-point geometry of one particle centre against a wall.
struct WallGeom {
  Real dist;  // distance from the centre to the contact point (signed for planes: < 0 behind)
  Vec3 en;    // unit normal from the wall contact point to the particle centre
  Vec3 q;     // contact point on the wall
};

struct Wall {
  WallShape shape = WallShape::plane;
  Index id = -1;                // assigned by DemSystem::add_wall, stable
  std::string name;             // for messages and output
  int material_type = 0;
  bool fluid_transparent = false;  // stored for the fluid coupling (e.g. the outlet screen)

  Vec3 origin = Vec3::Zero();   // plane: a point; rectangle: centre; cylinder: point on axis
  Vec3 normal = Vec3::UnitZ();  // plane/rectangle: unit normal towards particles; cylinder: axis
  Vec3 u = Vec3::UnitX(), v = Vec3::UnitY();  // rectangle in-plane unit axes
  Real half_u = 0, half_v = 0;  // rectangle half-extents, m
  Real radius = 0;              // cylinder radius, m
  bool inside = true;           // cylinder: particles inside (true) or outside
  Real axial_lo = 0, axial_hi = 0;  // cylinder extent along the axis from origin (for output;
                                    // contact is with the infinite cylinder)
  Real display_half_size = 0;   // plane: half side of the square written for output (0: 1 m)

  WallMotion motion = WallMotion::fixed;
  Vec3 velocity = Vec3::Zero();  // motion velocity (servo: current velocity along normal)
  ServoParams servo;

  // Results, updated every step.
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
  // Servo walls: the summed normal tangent stiffness (N/m) and dashpot (N s/m) of their
  // contacts at the last force evaluation, for the gain limit (see above).
  Real contact_stiffness = 0;
  Real contact_damping = 0;
  // Displacement since the last neighbour build (for the rebuild criterion).
  Vec3 moved = Vec3::Zero();

  // Factories (normals are normalised, axes checked).
  static Wall plane(const Vec3& point, const Vec3& normal);
  static Wall rectangle(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, Real half_u, Real half_v);
  static Wall cylinder(const Vec3& point_on_axis, const Vec3& axis, Real radius, bool particles_inside,
                       Real axial_lo = -0.5, Real axial_hi = 0.5);

  Wall& with_velocity(const Vec3& vel) { motion = WallMotion::velocity; velocity = vel; return *this; }
  Wall& with_servo(const ServoParams& p);
  Wall& fixed() { motion = WallMotion::fixed; velocity.setZero(); return *this; }

  // Geometry for a particle centre p.
  inline WallGeom closest(const Vec3& p) const {
    WallGeom g;
    switch (shape) {
      case WallShape::plane: {
        const Real s = (p - origin).dot(normal);
        g.dist = s;
        g.en = normal;
        g.q = p - s * normal;
        return g;
      }
      case WallShape::rectangle: {
        const Vec3 d = p - origin;
        const Real a = std::clamp(d.dot(u), -half_u, half_u);
        const Real b = std::clamp(d.dot(v), -half_v, half_v);
        g.q = origin + a * u + b * v;
        const Vec3 r = p - g.q;
        g.dist = r.norm();
        g.en = g.dist > 0 ? Vec3(r / g.dist) : normal;
        return g;
      }
      case WallShape::cylinder: {
        const Vec3 d = p - origin;
        const Vec3 radial = d - d.dot(normal) * normal;
        const Real rho = radial.norm();
        const Vec3 er = rho > 0 ? Vec3(radial / rho) : Vec3(u);
        if (inside) {
          g.dist = radius - rho;
          g.en = -er;
        } else {
          g.dist = rho - radius;
          g.en = er;
        }
        g.q = p - g.dist * g.en;
        return g;
      }
    }
    return g;
  }

  // Compressive load on the wall along its normal (servo input), N.
  Real normal_load() const { return -force.dot(normal); }

  // Advances the wall by dt with its current velocity.
  void move(Real dt) {
    const Vec3 dx = velocity * dt;
    origin += dx;
    moved += dx;
  }
  // Servo gain in use: the requested gain, capped at the stability limit of the contacts.
  Real servo_gain(Real dt) const {
    const Real response = contact_damping + contact_stiffness * dt;  // dF per unit speed
    return response > 0 ? std::min(servo.gain, 0.5 / response) : servo.gain;
  }
  // Servo: new velocity from the current load (call after the forces of a step of dt).
  void update_servo(Real dt) {
    if (motion != WallMotion::servo) return;
    const Real vn =
        std::clamp(servo_gain(dt) * (servo.target_force - normal_load()), -servo.max_speed, servo.max_speed);
    velocity = vn * normal;
  }

  // Surface as triangles for output (vertices in m, triangles as vertex index triples).
  void triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles,
                   int cylinder_segments = 48) const;
};

// The 8 pistons of a regular octagon around `centre` (axis along `axis`, 0/1/2): rectangles
// at centre-to-face distance `inradius`, normals pointing to the centre, side length
// 2 inradius tan(pi/8) (times side_factor), height 2 half_height along the axis.
std::vector<Wall> octagon_pistons(const Vec3& centre, int axis, Real inradius, Real half_height,
                                  Real side_factor = 1.0, Real angle = 0.0);

}  // namespace softsand::dem
