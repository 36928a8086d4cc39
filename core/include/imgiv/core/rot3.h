#pragma once
// Rot3: a rotation stored as a unit quaternion, perturbed on the right: R ⊕ δ = R Exp(δ).
// Every operation takes optional Jacobian outputs with respect to the right tangent spaces.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imgiv/core/so3_jacobians.h"

namespace imgiv {

class Rot3 {
 public:
  using Jacobian = Eigen::Matrix3d;
  static constexpr int kDim = 3;

  Rot3() : q_(Eigen::Quaterniond::Identity()) {}
  /// From a quaternion; normalized here.
  explicit Rot3(const Eigen::Quaterniond& q) : q_(q.normalized()) {}
  /// From a rotation matrix (orthonormal, det +1).
  explicit Rot3(const Eigen::Matrix3d& R) : q_(Eigen::Quaterniond(R).normalized()) {}

  static Rot3 Identity() { return Rot3(); }
  /// Rotation of angle yaw about z (ENU convention: counter-clockwise from east).
  static Rot3 Rz(double yaw);
  /// Exp: so(3) → SO(3). H = Jr(w).
  static Rot3 Exp(const Eigen::Vector3d& w, Jacobian* H = nullptr);
  /// Log: SO(3) → so(3), |w| ≤ π. H = Jr⁻¹(Log R).
  static Eigen::Vector3d Log(const Rot3& R, Jacobian* H = nullptr);

  const Eigen::Quaterniond& quaternion() const { return q_; }
  Eigen::Matrix3d matrix() const { return q_.toRotationMatrix(); }

  /// this * other. H1 = otherᵀ, H2 = I.
  Rot3 compose(const Rot3& other, Jacobian* H1 = nullptr, Jacobian* H2 = nullptr) const;
  Rot3 operator*(const Rot3& other) const { return Rot3(q_ * other.q_, true); }
  /// thisᵀ. H = -R.
  Rot3 inverse(Jacobian* H = nullptr) const;
  /// thisᵀ other. H1 = -otherᵀ this, H2 = I.
  Rot3 between(const Rot3& other, Jacobian* H1 = nullptr, Jacobian* H2 = nullptr) const;
  /// R p. H_R = -R [p]x, H_p = R.
  Eigen::Vector3d rotate(const Eigen::Vector3d& p, Jacobian* H_R = nullptr, Jacobian* H_p = nullptr) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p; }
  /// Rᵀ p. H_R = [Rᵀp]x, H_p = Rᵀ.
  Eigen::Vector3d unrotate(const Eigen::Vector3d& p, Jacobian* H_R = nullptr, Jacobian* H_p = nullptr) const;

  /// R Exp(delta).
  Rot3 retract(const Eigen::Vector3d& delta) const { return Rot3(q_ * Exp(delta).q_, true); }
  /// Log(thisᵀ other): the delta with this.retract(delta) == other.
  Eigen::Vector3d localCoordinates(const Rot3& other) const { return Log(between(other)); }

 private:
  // Keeps the quaternion as given, renormalizing only to undo round-off.
  Rot3(const Eigen::Quaterniond& q, bool) : q_(q) { q_.normalize(); }
  Eigen::Quaterniond q_;
};

}  // namespace imgiv
