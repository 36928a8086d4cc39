#pragma once
// Pose3: a (Rot3, Vector3) pair T = (R, t) mapping body to world: p_w = R p_b + t.
// Tangent vector [δθ; δt] (rotation first, as GTSAM): T ⊕ δ = (R Exp(δθ), t + δt).
// This product-manifold retraction (not the SE(3) exponential) is what VINS-style
// estimators use, and keeps position and rotation errors decoupled.
#include <Eigen/Core>

#include "imgiv/core/rot3.h"

namespace imgiv {

class Pose3 {
 public:
  using Jacobian = Eigen::Matrix<double, 6, 6>;
  using Jacobian36 = Eigen::Matrix<double, 3, 6>;
  using Tangent = Eigen::Matrix<double, 6, 1>;
  static constexpr int kDim = 6;

  Pose3() : t_(Eigen::Vector3d::Zero()) {}
  Pose3(const Rot3& R, const Eigen::Vector3d& t) : R_(R), t_(t) {}

  const Rot3& rotation() const { return R_; }
  const Eigen::Vector3d& translation() const { return t_; }

  /// this * other = (R1 R2, R1 t2 + t1).
  Pose3 compose(const Pose3& other, Jacobian* H1 = nullptr, Jacobian* H2 = nullptr) const;
  Pose3 operator*(const Pose3& other) const { return compose(other); }
  /// (Rᵀ, -Rᵀ t).
  Pose3 inverse(Jacobian* H = nullptr) const;
  /// R p + t: a body point in the world.
  Eigen::Vector3d transformFrom(const Eigen::Vector3d& p, Jacobian36* H_T = nullptr,
                                Eigen::Matrix3d* H_p = nullptr) const;
  /// Rᵀ (p - t): a world point in the body.
  Eigen::Vector3d transformTo(const Eigen::Vector3d& p, Jacobian36* H_T = nullptr,
                              Eigen::Matrix3d* H_p = nullptr) const;

  Pose3 retract(const Tangent& delta) const {
    return Pose3(R_.retract(delta.head<3>()), t_ + delta.tail<3>());
  }
  Tangent localCoordinates(const Pose3& other) const {
    Tangent d;
    d << R_.localCoordinates(other.R_), other.t_ - t_;
    return d;
  }

 private:
  Rot3 R_;
  Eigen::Vector3d t_;
};

}  // namespace imgiv
