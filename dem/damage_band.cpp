#include "dem/damage_band.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace softsand::dem {

namespace {

struct Moments {
  Vec3 mean = Vec3::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double weight = 0;
};

template <class W>
Moments moments(const std::vector<Vec3>& x, W&& w) {
  Moments m;
  for (std::size_t i = 0; i < x.size(); ++i) m.mean += w(i) * x[i], m.weight += w(i);
  if (!(m.weight > 0)) return m;
  m.mean /= m.weight;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3 d = x[i] - m.mean;
    m.cov += w(i) * d * d.transpose();
  }
  m.cov /= m.weight;
  return m;
}

}  // namespace

DamageBand damage_band(const std::vector<Vec3>& x, const std::vector<double>& damage, const Vec3& loading_axis,
                       double threshold) {
  DamageBand b;
  const std::size_t n = std::min(x.size(), damage.size());
  for (std::size_t i = 0; i < n; ++i) b.damaged_grains += damage[i] >= threshold && damage[i] > 0;
  if (b.damaged_grains < kMinBandGrains) return b;
  const Moments all = moments(x, [](std::size_t) { return 1.0; });
  const Moments dam = moments(x, [&](std::size_t i) { return i < n && damage[i] >= threshold ? damage[i] : 0.0; });
  b.centre = dam.mean;
  // The sample's moments as the metric: W = C_all^(-1/2), M = W C_dam W.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> sample(all.cov);
  if (sample.info() != Eigen::Success || !(sample.eigenvalues().minCoeff() > 0)) return b;
  const Eigen::Matrix3d w = sample.operatorInverseSqrt();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> band(w * dam.cov * w);
  if (band.info() != Eigen::Success) return b;
  const Eigen::Vector3d lam = band.eigenvalues();  // ascending
  if (!(lam(1) > 0)) return b;
  b.planarity = std::clamp(1.0 - std::sqrt(std::max(0.0, lam(0)) / lam(1)), 0.0, 1.0);
  // The thin direction v in whitened coordinates is the plane normal W v in real space (a plane
  // u . y = 0 of the whitened cloud is (W u) . x = 0).
  Vec3 normal = w * band.eigenvectors().col(0);
  normal.normalize();
  b.normal = normal;
  const double c = std::fabs(normal.dot(loading_axis.normalized()));
  b.inclination_deg = std::acos(std::clamp(c, 0.0, 1.0)) * 180.0 / std::numbers::pi;
  b.thickness_m = std::sqrt(12.0 * std::max(0.0, normal.dot(dam.cov * normal)));
  return b;
}

}  // namespace softsand::dem
