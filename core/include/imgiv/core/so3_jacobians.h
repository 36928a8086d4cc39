#pragma once
// Closed forms on SO(3): hat, right Jacobian of Exp and its inverse (Forster et al. 2017, eqs. 8-9).
#include <Eigen/Core>

namespace imgiv {

/// [w]x, the skew-symmetric matrix with [w]x v = w x v.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return S;
}

/// Right Jacobian of Exp: Exp(w + dw) ≈ Exp(w) Exp(Jr(w) dw).
Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& w);
/// Inverse of the right Jacobian: Log(Exp(w) Exp(dw)) ≈ w + Jr⁻¹(w) dw.
Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& w);

}  // namespace imgiv
