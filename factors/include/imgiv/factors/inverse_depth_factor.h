#pragma once
// The inverse-depth visual factor, eqs. (3)-(4) of the paper (VINS-Mono's ProjectionFactor):
// feature l is anchored in its first observing camera c_i by its normalized-plane bearing
// ū_i = (x_i, y_i, 1) (undistorted, z = 1) and inverse depth λ (1/z in c_i, L(l), Vector1);
// it is observed in camera c_j at ū_j. With T_bc = (R_bc, t_bc) the camera in the IMU body
// frame (p_b = R_bc p_c + t_bc), the point in c_j is
//   P_cj = R_bcᵀ (R_jᵀ (R_i (R_bc ū_i / λ + t_bc) + p_i − p_j) − t_bc),
// evaluated as λ P_cj (same projection for λ > 0, finite at small λ) and
//   e = π(P_cj) − ū_j,  π(P) = (P_x / P_z, P_y / P_z)        (unit plane, the default),
// or e = (f_x e_x, f_y e_y) in pixels (Units::kPixels). Noise: σ_px in pixels; on the unit
// plane it becomes (σ_px / f_x, σ_px / f_y) (focal lengths in pixels).
// Keys: P_i, Q_i, P_j, Q_j, L_l, and optionally the extrinsic T_bc as a Pose3 variable
// (tangent [δθ; δt], right perturbation). evaluateError returns false (never NaN) when
// λ ≤ 0 (point at infinity or behind c_i) or the point is not in front of c_j.
// Rows belong to SensorBlock::kVision with the feature id as block id.
//
// The anchor bearing: held at the observed ū_i (L_l a Vector1 λ, VINS-Mono's choice), or
// estimated (Options::anchor_bearing_state: L_l = (x_i, y_i, λ), a Vector3) with the anchor
// observation as its own factor, InverseDepthAnchorFactor: e = (x_i, y_i) − ū_i. Held, the
// anchor's pixel noise enters every residual of the landmark at once, a correlated error that
// independent factors cannot state; estimated, every factor of the landmark, the anchor's
// included, carries exactly one observation's independent noise.
//
// Noise: the pixel noise σ_px mapped to the unit plane through the camera's projection at the
// observation, e_px = J_π e with J_π = ∂(u, v)/∂(x, y) (Options::pixel_jacobian; away from the
// image centre a lens' distortion makes it differ from diag(f_x, f_y)): covariance
// σ_px² (J_πᵀ J_π)⁻¹ on the unit plane, or σ_px in pixels.
#include <memory>
#include <optional>

#include "imgiv/core/factor.h"
#include "imgiv/core/pose3.h"

namespace imgiv::factors {

class InverseDepthFactor : public Factor {
 public:
  enum class Units { kUnitPlane, kPixels };

  struct Options {
    Units units = Units::kUnitPlane;
    double fx = 1.0;        // focal lengths [px]
    double fy = 1.0;
    double sigma_px = 1.0;  // pixel noise σ
    double min_depth_m = 1e-3;  // P_cj,z below this (in metres) is "not in front of c_j"
    /// ∂(u, v)/∂(x, y) of the camera model at this observation (x, y on the unit plane);
    /// not set: diag(f_x, f_y).
    std::optional<Eigen::Matrix2d> pixel_jacobian;
    /// The landmark key holds (x_i, y_i, λ) (Vector3): the anchor bearing is estimated.
    bool anchor_bearing_state = false;
  };

  /// Fixed extrinsic T_bc.
  InverseDepthFactor(Key p_i, Key q_i, Key p_j, Key q_j, Key lambda_l,
                     const Eigen::Vector2d& uv_i, const Eigen::Vector2d& uv_j, const Pose3& T_bc,
                     const Options& options, std::int64_t feature_id,
                     RobustLoss::shared_ptr loss = nullptr);
  /// Estimated extrinsic: an extra key holding T_bc (Pose3).
  InverseDepthFactor(Key p_i, Key q_i, Key p_j, Key q_j, Key lambda_l, Key T_bc_key,
                     const Eigen::Vector2d& uv_i, const Eigen::Vector2d& uv_j,
                     const Options& options, std::int64_t feature_id,
                     RobustLoss::shared_ptr loss = nullptr);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;

  bool estimatesExtrinsic() const { return !T_bc_fixed_.has_value(); }
  /// The whitening of the observation's residual (unit plane or pixels, as Options says).
  static NoiseModel::shared_ptr noiseFor(const Options& options);
  const Eigen::Vector2d& uvAnchor() const { return uv_i_; }
  const Eigen::Vector2d& uvObserved() const { return uv_j_; }

 private:
  Eigen::Vector2d uv_i_, uv_j_;
  std::optional<Pose3> T_bc_fixed_;
  Options opt_;
};

/// The anchor observation of a landmark whose bearing is estimated (Options::anchor_bearing_state):
/// e = (x_i, y_i) − ū_i for L_l = (x_i, y_i, λ), with the noise of an observation
/// (InverseDepthFactor::noiseFor). Rows: SensorBlock::kVision, the feature id.
class InverseDepthAnchorFactor : public Factor {
 public:
  InverseDepthAnchorFactor(Key landmark, const Eigen::Vector2d& uv_i, const InverseDepthFactor::Options& options,
                           std::int64_t feature_id, RobustLoss::shared_ptr loss = nullptr);
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;
  const Eigen::Vector2d& uvAnchor() const { return uv_i_; }

 private:
  Eigen::Vector2d uv_i_;
  Eigen::Matrix2d to_units_;  // the unit plane to the residual's units (I, or J_π in pixels)
};

}  // namespace imgiv::factors
