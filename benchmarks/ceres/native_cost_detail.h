#pragma once
// What the native cost functions (native_cost_functions.cpp, native_estimator_costs.cpp) share:
// views of Ceres' raw arrays, a noise model's square-root information and the quaternion
// block's Jacobian.
#include <Eigen/Core>

#include "imgiv/core/noise_model.h"
#include "imgiv/core/rot3.h"
#include "native_cost_functions.h"

namespace imgiv::bench::native {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
// Ceres' Jacobian block: rows × parameter-block size, row-major (a column when the size is 1).
template <int M, int S>
using JacMap = Eigen::Map<Eigen::Matrix<double, M, S, (S == 1 ? Eigen::ColMajor : Eigen::RowMajor)>>;

// Writable views of Ceres' arrays (a function, so that `view(p) = …` is not a declaration).
template <int M, int S>
JacMap<M, S> jacobian(double* p) {
  return JacMap<M, S>(p);
}
template <int N>
Eigen::Map<Vec<N>> residual(double* p) {
  return Eigen::Map<Vec<N>>(p);
}

inline Rot3 rotation(const double* q) { return Rot3(Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(q))); }

template <int M>
Eigen::Matrix<double, M, M> sqrtInformation(const NoiseModel& noise) {
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(M, M);
  noise.whitenRowsInPlace(W);
  return W;
}

/// Writes W·J_θ·∂θ/∂q into a quaternion block's Jacobian.
template <int M>
void writeRotation(const Eigen::Matrix<double, M, M>& W, const Eigen::Matrix<double, M, 3>& J_theta, const double* q,
                   double* out) {
  jacobian<M, 4>(out) = W * J_theta * rightTangentToQuaternion(q);
}

/// The native cost functions of the GNSS factors and of those only the estimator's window has
/// (native_estimator_costs.cpp); nullptr for any other factor.
ceres::CostFunction* estimatorCostFunction(const Factor& f, const Values& initial, const NativeContext& context);

}  // namespace imgiv::bench::native
