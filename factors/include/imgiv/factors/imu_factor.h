#pragma once
// The IMU pre-integration factor, residual (2) of the paper (Forster et al. 2017, eq. 45;
// VINS-Mono's IMUFactor) between the keyframes i and j:
//   r_α = R_iᵀ (p_j − p_i − v_i Δt − ½ g_w Δt²) − Δα(b_i)
//   r_β = R_iᵀ (v_j − v_i − g_w Δt) − Δβ(b_i)
//   r_θ = Log(ΔR(b_i)ᵀ R_iᵀ R_j)
//   r_ba = b_a,j − b_a,i,   r_bg = b_g,j − b_g,i
// with Δα(b), Δβ(b), ΔR(b) the first-order bias-corrected pre-integration about b̂.
// Keys, in order: P_i (Vector3), Q_i (Rot3), V_i (Vector3), B_i ([b_a; b_g]), P_j, Q_j, V_j,
// B_j. Noise: the pre-integration's 15×15 covariance (bias rows: the random walks over Δt).
// Rows belong to SensorBlock::kImu with the interval's index as block id.
#include <memory>

#include "imgiv/core/factor.h"
#include "imgiv/factors/imu_preintegration.h"

namespace imgiv::factors {

class ImuFactor : public Factor {
 public:
  using shared_ptr = std::shared_ptr<ImuFactor>;

  /// Throws std::invalid_argument when pim holds fewer than three samples (two steps).
  ImuFactor(Key p_i, Key q_i, Key v_i, Key b_i, Key p_j, Key q_j, Key v_j, Key b_j,
            ImuPreintegration pim, std::int64_t interval_id,
            RobustLoss::shared_ptr loss = nullptr);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;

  const ImuPreintegration& preintegration() const { return pim_; }
  /// Re-integrates about bias_i when it has moved past the thresholds of ImuParams from the
  /// linearization bias; returns true when it did. Call between solver iterations (never
  /// inside one). The noise model keeps the covariance of the first integration: its
  /// dependence on the bias is second order, and core's Factor has no way to replace it.
  bool reintegrateIfNeeded(const Vector6& bias_i);

 private:
  ImuPreintegration pim_;
};

}  // namespace imgiv::factors
