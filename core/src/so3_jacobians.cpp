#include "imgiv/core/so3_jacobians.h"

#include <cmath>

namespace imgiv {

// Jr(w) = I − (1 − cos θ)/θ² [w]x + (θ − sin θ)/θ³ [w]x²  (Forster et al. 2017, eq. 8).
Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = skew(w);
  if (theta2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(theta)) / theta2 * W +
         (theta - std::sin(theta)) / (theta2 * theta) * W * W;
}

// Jr⁻¹(w) = I + ½ [w]x + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [w]x²  (Forster et al. 2017, eq. 9).
Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = skew(w);
  if (theta2 < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 12.0;
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() + 0.5 * W +
         (1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta))) * W * W;
}

}  // namespace imgiv
