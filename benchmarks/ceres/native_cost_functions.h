#pragma once
// The reference window's residuals as a Ceres user writes them (GVINS / VINS-Mono style):
// one fixed-size ceres::SizedCostFunction per residual type, analytic Jacobians computed in
// the cost function from the raw parameter arrays, rotations as Eigen-ordered quaternions
// (x, y, z, w) on Ceres' own ceres::EigenQuaternionManifold. The residual of each is the
// same function as the imgiv factor it replaces (the factor's header states it), whitened by
// the factor's noise model (a fixed square-root information matrix, taken at construction).
//
// The quaternion Jacobians: each rotation Jacobian is first formed in the right-perturbation
// tangent (R Exp(θ), as the factors' math) and then mapped to the 4 quaternion coefficients by
// ∂θ/∂q = 2 Q_R(q)ᵀ, Q_R(q) = ∂(q ⊗ (v, 0))/∂v; Ceres multiplies it by the manifold's
// PlusJacobian, so the tangent Jacobian it uses is exact whatever its own Plus convention.
#include <map>
#include <memory>
#include <optional>

#include <ceres/ceres.h>

#include "imgiv/core/factor.h"
#include "imgiv/core/pose3.h"
#include "imgiv/core/values.h"
#include "imgiv/factors/gnss_receiver_model.h"
#include "reference_window.h"

namespace imgiv::bench {

/// ∂θ/∂q (3×4, row-major) of the right perturbation at the unit quaternion q (x, y, z, w).
Eigen::Matrix<double, 3, 4> rightTangentToQuaternion(const double* q);

/// What the native cost functions need beyond a factor's public data: the camera extrinsic of
/// the visual factors, the ECEF anchor of the Dopplers (the pseudoranges hold theirs), and how
/// each variable is stored (the marginalization prior's blocks).
struct NativeContext {
  Pose3 T_bc;
  std::optional<factors::EcefAnchor> anchor;
  const std::map<Key, VariableKind>* kinds = nullptr;
};

/// A native cost function with the same residual as `factor`: ImuFactor; InverseDepthFactor with
/// a fixed extrinsic T_bc, its landmark λ or (x_i, y_i, λ), and InverseDepthAnchorFactor;
/// PseudorangeFactor at a keyframe without lever arm, and CorrelatedPseudorangeFactor around one
/// (1–4 error states); DopplerFactor at a keyframe without lever arm; GaussMarkovFactor,
/// StationaryPriorFactor; ClockBiasFactor, ClockDriftFactor; PriorFactor of a vector or of Rot3;
/// the marginalization's LinearPriorFactor. Data the factor classes keep private (a prior's
/// mean, a Gauss-Markov link's φ) is recovered from their error and Jacobian at `initial`.
/// Throws std::invalid_argument for any other factor.
ceres::CostFunction* makeNativeCostFunction(const Factor::shared_ptr& factor, const Values& initial,
                                            const NativeContext& context);

}  // namespace imgiv::bench
