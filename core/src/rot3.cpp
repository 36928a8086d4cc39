#include "imgiv/core/rot3.h"

#include <cmath>

namespace imgiv {

Rot3 Rot3::Rz(double yaw) {
  return Rot3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), true);
}

Rot3 Rot3::Exp(const Eigen::Vector3d& w, Jacobian* H) {
  if (H) *H = rightJacobianSO3(w);
  const double theta2 = w.squaredNorm();
  Eigen::Quaterniond q;
  if (theta2 < 1e-16) {
    // Second-order series of (cos θ/2, sin(θ/2)/θ · w).
    q = Eigen::Quaterniond(1.0 - theta2 / 8.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
  } else {
    const double theta = std::sqrt(theta2);
    const double s = std::sin(0.5 * theta) / theta;
    q = Eigen::Quaterniond(std::cos(0.5 * theta), s * w.x(), s * w.y(), s * w.z());
  }
  return Rot3(q, true);
}

Eigen::Vector3d Rot3::Log(const Rot3& R, Jacobian* H) {
  Eigen::Quaterniond q = R.q_;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the short way round: θ ≤ π
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  Eigen::Vector3d w;
  if (sin_half < 1e-10) {
    w = 2.0 * v / q.w();  // θ ≈ 2 sin(θ/2)/cos(θ/2) for small θ
  } else {
    const double theta = 2.0 * std::atan2(sin_half, q.w());
    w = theta / sin_half * v;
  }
  if (H) *H = rightJacobianInverseSO3(w);
  return w;
}

Rot3 Rot3::compose(const Rot3& other, Jacobian* H1, Jacobian* H2) const {
  if (H1) *H1 = other.matrix().transpose();
  if (H2) H2->setIdentity();
  return *this * other;
}

Rot3 Rot3::inverse(Jacobian* H) const {
  if (H) *H = -matrix();
  return Rot3(q_.conjugate(), true);
}

Rot3 Rot3::between(const Rot3& other, Jacobian* H1, Jacobian* H2) const {
  Rot3 result(q_.conjugate() * other.q_, true);
  if (H1) *H1 = -result.matrix().transpose();
  if (H2) H2->setIdentity();
  return result;
}

Eigen::Vector3d Rot3::rotate(const Eigen::Vector3d& p, Jacobian* H_R, Jacobian* H_p) const {
  const Eigen::Matrix3d R = matrix();
  if (H_R) *H_R = -R * skew(p);
  if (H_p) *H_p = R;
  return R * p;
}

Eigen::Vector3d Rot3::unrotate(const Eigen::Vector3d& p, Jacobian* H_R, Jacobian* H_p) const {
  const Eigen::Matrix3d Rt = matrix().transpose();
  const Eigen::Vector3d q = Rt * p;
  if (H_R) *H_R = skew(q);
  if (H_p) *H_p = Rt;
  return q;
}

}  // namespace imgiv
