#pragma once
// Basic numeric types shared by every module.
#include <Eigen/Core>
#include <cstdint>

namespace softsand {

using Real = double;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::int64_t;

}  // namespace softsand
