#pragma once
// What the native cost functions (native_cost_functions.cpp, native_estimator_costs.cpp) share:
// views of Ceres' raw arrays, a noise model's square-root information, the quaternion block's
// Jacobian, and the pseudorange geometry of eq. (6) that the plain and the error-state
// pseudoranges both evaluate.
#include <Eigen/Core>

#include "imgiv/core/geodesy.h"
#include "imgiv/core/noise_model.h"
#include "imgiv/core/rot3.h"
#include "imgiv/factors/pseudorange_factor.h"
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

/// The pseudorange of eq. (6) at a keyframe without lever arm, unwhitened, from the raw
/// position, clock (4 systems) and yaw arrays: e and its Jacobians (any of them nullptr).
class PseudorangeGeometry {
 public:
  explicit PseudorangeGeometry(const factors::PseudorangeFactor& f);
  bool evaluate(const double* p, const double* clocks, const double* yaw, double* e, Eigen::RowVector3d* de_dp,
                double* de_dyaw) const;
  int system() const { return system_; }

 private:
  static constexpr double kw_ = geodesy::kEarthRotationRate / geodesy::kSpeedOfLight;  // Sagnac
  factors::EcefAnchor anchor_;
  Vec3 ps_, d0_;
  int system_;
  double d0_norm_ = 0, constant_m_ = 0;
};

/// The native cost functions of the factors only the estimator's window has
/// (native_estimator_costs.cpp); nullptr for any other factor.
ceres::CostFunction* estimatorCostFunction(const Factor& f, const Values& initial, const NativeContext& context);

}  // namespace imgiv::bench::native
