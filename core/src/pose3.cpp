#include "imgiv/core/pose3.h"

namespace imgiv {

// Tangent order [δθ; δt] with T ⊕ δ = (R Exp(δθ), t + δt).
Pose3 Pose3::compose(const Pose3& other, Jacobian* H1, Jacobian* H2) const {
  const Eigen::Matrix3d R1 = R_.matrix();
  if (H1) {
    H1->setZero();
    H1->block<3, 3>(0, 0) = other.R_.matrix().transpose();
    H1->block<3, 3>(3, 0) = -R1 * skew(other.t_);
    H1->block<3, 3>(3, 3).setIdentity();
  }
  if (H2) {
    H2->setZero();
    H2->block<3, 3>(0, 0).setIdentity();
    H2->block<3, 3>(3, 3) = R1;
  }
  return Pose3(R_ * other.R_, R1 * other.t_ + t_);
}

Pose3 Pose3::inverse(Jacobian* H) const {
  const Eigen::Matrix3d Rt = R_.matrix().transpose();
  const Eigen::Vector3d t_inv = -Rt * t_;
  if (H) {
    H->setZero();
    H->block<3, 3>(0, 0) = -R_.matrix();
    H->block<3, 3>(3, 0) = skew(t_inv);  // d(−Exp(δθ)ᵀ Rᵀ t) = −[Rᵀt]x δθ = [t_inv]x δθ
    H->block<3, 3>(3, 3) = -Rt;
  }
  return Pose3(R_.inverse(), t_inv);
}

Eigen::Vector3d Pose3::transformFrom(const Eigen::Vector3d& p, Jacobian36* H_T,
                                     Eigen::Matrix3d* H_p) const {
  const Eigen::Matrix3d R = R_.matrix();
  if (H_T) {
    H_T->block<3, 3>(0, 0) = -R * skew(p);
    H_T->block<3, 3>(0, 3).setIdentity();
  }
  if (H_p) *H_p = R;
  return R * p + t_;
}

Eigen::Vector3d Pose3::transformTo(const Eigen::Vector3d& p, Jacobian36* H_T,
                                   Eigen::Matrix3d* H_p) const {
  const Eigen::Matrix3d Rt = R_.matrix().transpose();
  const Eigen::Vector3d q = Rt * (p - t_);
  if (H_T) {
    H_T->block<3, 3>(0, 0) = skew(q);
    H_T->block<3, 3>(0, 3) = -Rt;
  }
  if (H_p) *H_p = Rt;
  return q;
}

}  // namespace imgiv
