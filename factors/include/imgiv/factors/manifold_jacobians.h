#pragma once
// Jacobians of ManifoldTraits<T>::local and of the relative value ("between") of two
// variables, which core's ManifoldTraits does not offer; used by PriorFactor and
// BetweenFactor. Closed forms for fixed-size vectors, double, Rot3 and Pose3 (product
// retraction, tangent [δθ; δt]); any other type falls back on central differences.
#include <Eigen/Core>

#include "imgiv/core/manifold_traits.h"
#include "imgiv/core/so3_jacobians.h"

namespace imgiv::factors {

template <class T>
struct ManifoldJacobians {
  static constexpr int N = ManifoldTraits<T>::kDim;
  using Matrix = Eigen::Matrix<double, N, N>;
  using Tangent = Eigen::Matrix<double, N, 1>;

  static Tangent local(const T& a, const T& b) {
    Tangent d;
    ManifoldTraits<T>::local(a, b, d.data());
    return d;
  }
  /// ∂ local(a, b ⊕ δ) / ∂δ at δ = 0 (numerical fallback).
  static Matrix localJacobianWrtSecond(const T& a, const T& b) {
    Matrix J;
    const double h = 1e-6;
    for (int i = 0; i < N; ++i) {
      Tangent d = Tangent::Zero();
      d[i] = h;
      const T bp = ManifoldTraits<T>::retract(b, d.data());
      d[i] = -h;
      const T bm = ManifoldTraits<T>::retract(b, d.data());
      J.col(i) = (local(a, bp) - local(a, bm)) / (2.0 * h);
    }
    return J;
  }
};

template <int M>
struct ManifoldJacobians<Eigen::Matrix<double, M, 1>> {
  static constexpr int N = M;
  using T = Eigen::Matrix<double, M, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  using Tangent = T;
  static Tangent local(const T& a, const T& b) { return b - a; }
  static Matrix localJacobianWrtSecond(const T&, const T&) { return Matrix::Identity(); }
  /// between(a, b) = b − a; H_a = −I, H_b = I.
  static T between(const T& a, const T& b, Matrix* Ha, Matrix* Hb) {
    if (Ha) *Ha = -Matrix::Identity();
    if (Hb) *Hb = Matrix::Identity();
    return b - a;
  }
};

template <>
struct ManifoldJacobians<double> {
  static constexpr int N = 1;
  using Matrix = Eigen::Matrix<double, 1, 1>;
  using Tangent = Eigen::Matrix<double, 1, 1>;
  static Tangent local(double a, double b) { return Tangent(b - a); }
  static Matrix localJacobianWrtSecond(double, double) { return Matrix::Identity(); }
  static double between(double a, double b, Matrix* Ha, Matrix* Hb) {
    if (Ha) *Ha = -Matrix::Identity();
    if (Hb) *Hb = Matrix::Identity();
    return b - a;
  }
};

template <>
struct ManifoldJacobians<Rot3> {
  static constexpr int N = 3;
  using Matrix = Eigen::Matrix3d;
  using Tangent = Eigen::Vector3d;
  static Tangent local(const Rot3& a, const Rot3& b) { return a.localCoordinates(b); }
  /// Log(aᵀ b Exp(δ)) ≈ Log(aᵀ b) + Jr⁻¹ δ.
  static Matrix localJacobianWrtSecond(const Rot3& a, const Rot3& b) {
    return rightJacobianInverseSO3(a.localCoordinates(b));
  }
  static Rot3 between(const Rot3& a, const Rot3& b, Matrix* Ha, Matrix* Hb) {
    return a.between(b, Ha, Hb);
  }
};

template <>
struct ManifoldJacobians<Pose3> {
  static constexpr int N = 6;
  using Matrix = Eigen::Matrix<double, 6, 6>;
  using Tangent = Pose3::Tangent;
  static Tangent local(const Pose3& a, const Pose3& b) { return a.localCoordinates(b); }
  static Matrix localJacobianWrtSecond(const Pose3& a, const Pose3& b) {
    Matrix J = Matrix::Identity();
    J.block<3, 3>(0, 0) = rightJacobianInverseSO3(a.rotation().localCoordinates(b.rotation()));
    return J;
  }
  /// a⁻¹ b = (R_aᵀ R_b, R_aᵀ (t_b − t_a)), Jacobians for the product retraction.
  static Pose3 between(const Pose3& a, const Pose3& b, Matrix* Ha, Matrix* Hb) {
    Eigen::Matrix3d HRa, HRb;
    const Rot3 R = a.rotation().between(b.rotation(), &HRa, &HRb);
    const Eigen::Matrix3d Rat = a.rotation().matrix().transpose();
    const Eigen::Vector3d t = Rat * (b.translation() - a.translation());
    if (Ha) {
      Ha->setZero();
      Ha->block<3, 3>(0, 0) = HRa;
      Ha->block<3, 3>(3, 0) = skew(t);
      Ha->block<3, 3>(3, 3) = -Rat;
    }
    if (Hb) {
      Hb->setZero();
      Hb->block<3, 3>(0, 0) = HRb;
      Hb->block<3, 3>(3, 3) = Rat;
    }
    return Pose3(R, t);
  }
};

}  // namespace imgiv::factors
