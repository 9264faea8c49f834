#pragma once
// Where the damage of a loaded sample localises: the damaged grains' positions are compared
// with the whole sample's. Both clouds' second moments are taken, the damaged one is
// expressed in the coordinates in which the sample's is isotropic (so a tall cylinder's shape
// does not pass for a band), and its thinnest direction is the normal of the band: a shear
// band is a plane inclined to the loading axis, axial splitting a plane containing it, and
// diffuse damage has no thin direction at all.
#include "core/types.hpp"

#include <vector>

namespace softsand::dem {

struct DamageBand {
  Index damaged_grains = 0;  // grains at or above the damage threshold
  // 1 - (thinnest / middle) extent of the damaged cloud, relative to the sample's: 0 for damage
  // spread like the sample, towards 1 for a thin plane.
  double planarity = 0;
  // Angle between the band's plane and the plane normal to the loading axis, degrees: 0 a
  // horizontal band, 45-70 a shear band, 90 a plane containing the axis (axial splitting).
  double inclination_deg = 0;
  Vec3 normal = Vec3::Zero();  // unit normal of the band
  Vec3 centre = Vec3::Zero();  // damage-weighted centroid of the damaged grains, m
  double thickness_m = 0;      // sqrt(12) x the damaged cloud's sd along the normal (a slab's width)
};

// Grains with damage >= threshold make up the band, each weighted by its damage. Fewer than
// kMinBandGrains such grains, or a degenerate sample: damaged_grains set and the rest 0 (a
// handful of grains says nothing about a plane).
constexpr Index kMinBandGrains = 10;
DamageBand damage_band(const std::vector<Vec3>& x, const std::vector<double>& damage, const Vec3& loading_axis,
                       double threshold);

}  // namespace softsand::dem
