#include "dem/region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace softsand::dem {

namespace {
void check_axis(int axis) {
  if (axis < 0 || axis > 2) throw InputError("dem: region axis must be 0 (x), 1 (y) or 2 (z)");
}
}  // namespace

Region Region::box(const Vec3& lo, const Vec3& hi) {
  for (int a = 0; a < 3; ++a)
    if (!(hi[a] > lo[a])) throw InputError("dem: box region needs hi > lo on every axis");
  Region r;
  r.kind_ = Kind::box;
  r.lo_ = lo;
  r.hi_ = hi;
  r.bbox_lo_ = lo;
  r.bbox_hi_ = hi;
  return r;
}

Region Region::cylinder(const Vec3& centre, int axis, Real radius, Real lo, Real hi) {
  check_axis(axis);
  if (!(radius > 0) || !(hi > lo)) throw InputError("dem: cylinder region needs radius > 0 and hi > lo");
  Region r;
  r.kind_ = Kind::cylinder;
  r.centre_ = centre;
  r.axis_ = axis;
  r.radius_ = radius;
  r.alo_ = lo;
  r.ahi_ = hi;
  r.bbox_lo_ = centre - Vec3::Constant(radius);
  r.bbox_hi_ = centre + Vec3::Constant(radius);
  r.bbox_lo_[axis] = lo;
  r.bbox_hi_[axis] = hi;
  return r;
}

Region Region::octagonal_prism(const Vec3& centre, int axis, Real inradius, Real lo, Real hi, Real angle) {
  Region r = cylinder(centre, axis, inradius / std::cos(std::numbers::pi / 8), lo, hi);
  r.kind_ = Kind::octagonal_prism;
  r.radius_ = inradius;
  r.angle_ = angle;
  return r;
}

Real Region::signed_distance(const Vec3& p) const {
  switch (kind_) {
    case Kind::box: {
      Real d = std::numeric_limits<Real>::infinity();
      for (int a = 0; a < 3; ++a) d = std::min({d, p[a] - lo_[a], hi_[a] - p[a]});
      return d;
    }
    case Kind::cylinder:
    case Kind::octagonal_prism: {
      const int a1 = (axis_ + 1) % 3, a2 = (axis_ + 2) % 3;
      const Real u = p[a1] - centre_[a1], w = p[a2] - centre_[a2];
      Real d = std::min(p[axis_] - alo_, ahi_ - p[axis_]);
      if (kind_ == Kind::cylinder) return std::min(d, radius_ - std::hypot(u, w));
      for (int k = 0; k < 8; ++k) {
        const Real phi = angle_ + k * std::numbers::pi / 4;
        d = std::min(d, radius_ - (u * std::cos(phi) + w * std::sin(phi)));
      }
      return d;
    }
  }
  return 0.0;
}

Real Region::volume() const {
  switch (kind_) {
    case Kind::box: return (hi_ - lo_).prod();
    case Kind::cylinder: return std::numbers::pi * radius_ * radius_ * (ahi_ - alo_);
    case Kind::octagonal_prism:  // area of a regular octagon of inradius a: 8 a^2 tan(pi/8)
      return 8.0 * radius_ * radius_ * std::tan(std::numbers::pi / 8) * (ahi_ - alo_);
  }
  return 0.0;
}

std::string Region::describe() const {
  std::ostringstream s;
  switch (kind_) {
    case Kind::box:
      s << "box [" << lo_.transpose() << "] - [" << hi_.transpose() << "] m";
      break;
    case Kind::cylinder:
      s << "cylinder radius " << radius_ << " m, axis " << "xyz"[axis_] << " from " << alo_ << " to " << ahi_ << " m";
      break;
    case Kind::octagonal_prism:
      s << "octagonal prism inradius " << radius_ << " m, axis " << "xyz"[axis_] << " from " << alo_ << " to "
        << ahi_ << " m";
      break;
  }
  return s.str();
}

}  // namespace softsand::dem
