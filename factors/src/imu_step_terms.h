#pragma once
// The terms of one mid-point pre-integration step and of its linearization (derivation in
// imu_preintegration.h), shared by the step itself (ImuPreintegration::integrateStep) and by the
// influence of single samples on the increments (imu_sample_influence.h).
#include <Eigen/Core>

#include "imgiv/core/rot3.h"
#include "imgiv/core/so3_jacobians.h"
#include "imgiv/factors/imu_preintegration.h"

namespace imgiv::factors::detail {

struct ImuStepTerms {
  double dt = 0.0;
  Rot3 R1rot;                // ΔR_{k+1} = ΔR_k Exp(ω̄ δt)
  Eigen::Matrix3d R0, R1;    // ΔR_k, ΔR_{k+1}
  Eigen::Matrix3d dRt;       // Exp(ω̄ δt)ᵀ
  Eigen::Matrix3d Jr;        // right Jacobian of Exp at ω̄ δt
  Eigen::Vector3d acc;       // ā, the mid-point specific force in b_i
  // δā = A_θ δθ_k − R̄ (δb_a + n_a) + A_bg (δb_g + n_g)
  Eigen::Matrix3d A_theta, R_bar, A_bg;
};

/// The step from s0 to s1 about the linearization biases, with ΔR_k = dR_k.
inline ImuStepTerms imuStepTerms(const Rot3& dR_k, const Vector6& bias_hat, const ImuSample& s0, const ImuSample& s1) {
  ImuStepTerms t;
  t.dt = s1.t_s - s0.t_s;
  const Eigen::Vector3d ba = bias_hat.head<3>(), bg = bias_hat.tail<3>();
  const Eigen::Vector3d w = 0.5 * (s0.gyr + s1.gyr) - bg;
  const Eigen::Vector3d a0 = s0.acc - ba, a1 = s1.acc - ba;
  const Rot3 dR = Rot3::Exp(w * t.dt, &t.Jr);
  t.R0 = dR_k.matrix();
  t.R1rot = dR_k * dR;
  t.R1 = t.R1rot.matrix();
  t.dRt = dR.matrix().transpose();
  t.acc = 0.5 * (t.R0 * a0 + t.R1 * a1);
  t.A_theta = -0.5 * (t.R0 * skew(a0) + t.R1 * skew(a1) * t.dRt);
  t.R_bar = 0.5 * (t.R0 + t.R1);
  t.A_bg = 0.5 * t.R1 * skew(a1) * t.Jr * t.dt;
  return t;
}

}  // namespace imgiv::factors::detail
