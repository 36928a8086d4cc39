#pragma once
// What a type must offer to be a variable: its tangent dimension, retract and local.
// Specialized here for fixed-size Eigen vectors, double, Rot3 and Pose3; a user type
// gets in by specializing ManifoldTraits<T>.
#include <Eigen/Core>

#include "imgiv/core/pose3.h"
#include "imgiv/core/rot3.h"

namespace imgiv {

template <class T>
struct ManifoldTraits;

template <int N>
struct ManifoldTraits<Eigen::Matrix<double, N, 1>> {
  static_assert(N > 0, "variables have a fixed, positive size");
  using Type = Eigen::Matrix<double, N, 1>;
  static constexpr int kDim = N;
  static Type retract(const Type& x, const double* delta) {
    return x + Eigen::Map<const Type>(delta);
  }
  static void local(const Type& x, const Type& y, double* out) {
    Eigen::Map<Type> d(out);
    d = y - x;
  }
};

template <>
struct ManifoldTraits<double> {
  static constexpr int kDim = 1;
  static double retract(double x, const double* delta) { return x + delta[0]; }
  static void local(double x, double y, double* out) { out[0] = y - x; }
};

template <>
struct ManifoldTraits<Rot3> {
  static constexpr int kDim = 3;
  static Rot3 retract(const Rot3& x, const double* delta) {
    return x.retract(Eigen::Map<const Eigen::Vector3d>(delta));
  }
  static void local(const Rot3& x, const Rot3& y, double* out) {
    Eigen::Map<Eigen::Vector3d> d(out);
    d = x.localCoordinates(y);
  }
};

template <>
struct ManifoldTraits<Pose3> {
  static constexpr int kDim = 6;
  static Pose3 retract(const Pose3& x, const double* delta) {
    return x.retract(Eigen::Map<const Pose3::Tangent>(delta));
  }
  static void local(const Pose3& x, const Pose3& y, double* out) {
    Eigen::Map<Pose3::Tangent> d(out);
    d = x.localCoordinates(y);
  }
};

}  // namespace imgiv
