#pragma once
// Regions for inserting, deleting and measuring: box, cylinder and octagonal prism, each
// with its axis along x, y or z. All convex; lengths in m.
//   signed_distance(p) > 0 inside: exact distance to the boundary inside; outside a lower
//   bound of the distance (negative), exact enough to decide "sphere fully outside".
#include "core/error.hpp"
#include "core/types.hpp"

#include <string>

namespace softsand::dem {

class Region {
 public:
  enum class Kind { box, cylinder, octagonal_prism };

  static Region box(const Vec3& lo, const Vec3& hi);
  // Cylinder of `radius` around the line through `centre` along `axis` (0, 1, 2), between
  // lo and hi along that axis.
  static Region cylinder(const Vec3& centre, int axis, Real radius, Real lo, Real hi);
  // Regular octagonal prism: `inradius` is the centre-to-face distance; the first face
  // normal is at `angle` (rad) from the first perpendicular axis.
  static Region octagonal_prism(const Vec3& centre, int axis, Real inradius, Real lo, Real hi, Real angle = 0.0);

  Kind kind() const { return kind_; }
  bool contains(const Vec3& p) const { return signed_distance(p) >= 0.0; }
  Real signed_distance(const Vec3& p) const;
  Vec3 bbox_lo() const { return bbox_lo_; }
  Vec3 bbox_hi() const { return bbox_hi_; }
  Real volume() const;
  std::string describe() const;

 private:
  Kind kind_ = Kind::box;
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();  // box
  Vec3 centre_ = Vec3::Zero();
  int axis_ = 2;
  Real radius_ = 0, alo_ = 0, ahi_ = 0, angle_ = 0;
  Vec3 bbox_lo_ = Vec3::Zero(), bbox_hi_ = Vec3::Zero();
};

}  // namespace softsand::dem
