#pragma once
// IMU pre-integration between two keyframes i and j (Forster et al. 2017, "On-manifold
// preintegration for real-time visual-inertial odometry", T-RO; mid-point rule of VINS-Mono).
//
// With body b, world w, gravity g_w (a vector in w, default (0, 0, −9.81) m/s²), specific
// force a_m = R_wbᵀ (a_w − g_w) + b_a + n_a and rate ω_m = ω + b_g + n_g, the pre-integrated
// quantities over [t_i, t_j] in the frame b_i are, with the linearization biases b̂:
//   ΔR_{k+1} = ΔR_k Exp(ω̄ δt),   ω̄ = ½(ω_k + ω_{k+1}) − b̂_g,
//   ā = ½(ΔR_k (a_k − b̂_a) + ΔR_{k+1} (a_{k+1} − b̂_a)),
//   Δβ_{k+1} = Δβ_k + ā δt,   Δα_{k+1} = Δα_k + Δβ_k δt + ½ ā δt²,
// so that p_j = p_i + v_i Δt + ½ g_w Δt² + R_i Δα, v_j = v_i + g_w Δt + R_i Δβ,
// R_j = R_i ΔR (with true biases and no noise).
//
// Error state δ = [δα, δβ, δθ, δb_a, δb_g] (15, the order of the residual (2)), defined by
// true = estimate ⊕ δ (ΔR_true = ΔR Exp(δθ)). Its covariance follows
// Σ_{k+1} = F Σ_k Fᵀ + G Q Gᵀ with Q = diag(σ_a²/δt, σ_g²/δt, σ_ba² δt, σ_bg² δt): the
// continuous densities per √Hz made discrete with the sample interval δt (one white-noise
// sample per step, as the sensor's anti-aliased output is; the mid-point mean of two
// samples sees it once per step), plus the unknown motion of a gap (ImuParams::gap_accel_sigma).
// The product of the F's is the first-order Jacobian of (Δα, Δβ, δθ) with respect to the biases
// (Forster eqs. 44-45), used to correct for a small bias change without re-integrating; past a
// threshold the caller re-integrates.
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/rot3.h"

namespace imgiv::factors {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix15 = Eigen::Matrix<double, 15, 15>;

/// Sensor noise (continuous-time, as in Kalibr/EuRoC YAML) and the model's constants.
struct ImuParams {
  double accel_noise_density = 2.0e-3;    // σ_a  [m/s²/√Hz]
  double gyro_noise_density = 1.6968e-4;  // σ_g  [rad/s/√Hz]
  double accel_random_walk = 3.0e-3;      // σ_ba [m/s³/√Hz]
  double gyro_random_walk = 1.9393e-5;    // σ_bg [rad/s²/√Hz]
  Eigen::Vector3d gravity_w = Eigen::Vector3d(0.0, 0.0, -9.81);  // g in w [m/s²]
  /// Re-integrate when |b_a − b̂_a| or |b_g − b̂_g| exceeds these (VINS uses 0.1 and 0.01).
  double accel_bias_reintegration_threshold = 0.1;   // [m/s²]
  double gyro_bias_reintegration_threshold = 0.01;   // [rad/s]
  /// A step between two samples longer than this is a gap in the stream (a dropout). The two
  /// samples that bound it say nothing of the motion inside, so over the gap the specific force
  /// and the rate are the line between them ± these σ, an error constant over the step: its
  /// Q terms are σ_a²/δt + gap_accel_sigma² and σ_g²/δt + gap_gyro_sigma² (Δβ then errs by
  /// gap_accel_sigma δt, Δα by ½ gap_accel_sigma δt², δθ by gap_gyro_sigma δt). Without them a
  /// gap would be the best-known step of all (σ²/δt falls with δt).
  double max_sample_interval_s = 0.05;  // [s]
  double gap_accel_sigma = 2.0;         // [m/s²]: a person or a car changing speed
  double gap_gyro_sigma = 0.5;          // [rad/s]: turning

  /// Gravity along −z of w with the given magnitude.
  static ImuParams withGravity(double magnitude_mps2) {
    ImuParams p;
    p.gravity_w = Eigen::Vector3d(0.0, 0.0, -magnitude_mps2);
    return p;
  }
};

/// One IMU sample: time [s], specific force [m/s²] and angular rate [rad/s] in b.
struct ImuSample {
  double t_s = 0.0;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyr = Eigen::Vector3d::Zero();

  /// Linear interpolation of two samples at time t (a < t < b or at an end).
  static ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t);
};

class ImuPreintegration {
 public:
  /// bias_hat = [b̂_a; b̂_g], the linearization point.
  explicit ImuPreintegration(std::shared_ptr<const ImuParams> params,
                             const Vector6& bias_hat = Vector6::Zero());

  /// Adds a sample; the first one only marks the start of the interval (t_i), each later one
  /// integrates [t_prev, t] with the mid-point rule. Samples must be in increasing time.
  /// Throws std::invalid_argument when t does not increase.
  void addSample(const ImuSample& sample);
  void addSample(double t_s, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr) {
    addSample(ImuSample{t_s, acc, gyr});
  }
  /// Adds the part of a time-ordered sample stream that covers [t_i, t_j]: samples
  /// interpolated at t_i and t_j (linearly) and every sample strictly between (those within
  /// 0.1 ms of an end are dropped in favour of the interpolated one); with none between (the
  /// interval inside a gap of the stream), also one interpolated at the middle. The pre-integration
  /// must be empty. Throws std::invalid_argument when the stream does not cover [t_i, t_j]
  /// or t_j ≤ t_i.
  void addSamplesBetween(const std::vector<ImuSample>& stream, double t_i, double t_j);
  /// addSamplesBetween in its three parts, for a pre-integration extended to later and later
  /// t_j (RunningPreintegration): the checks; the sample interpolated at t_i (on an empty
  /// pre-integration); the stream's samples after the last one added that lie strictly
  /// between t_i and t_j (0.1 ms off both ends); the sample interpolated at t_j.
  static void checkCovers(const std::vector<ImuSample>& stream, double t_i, double t_j);
  void addStartSample(const std::vector<ImuSample>& stream, double t_i);
  void addInnerSamples(const std::vector<ImuSample>& stream, double t_i, double t_j);
  void addEndSample(const std::vector<ImuSample>& stream, double t_j);
  /// Re-integrates all samples about a new linearization bias.
  void reintegrate(const Vector6& bias_hat);
  /// True when bias is past the configured thresholds from the linearization bias.
  bool needsReintegration(const Vector6& bias) const;

  const ImuParams& params() const { return *params_; }
  const Vector6& biasHat() const { return bias_hat_; }
  double deltaT() const { return delta_t_; }
  const Eigen::Vector3d& deltaAlpha() const { return alpha_; }  // Δα [m]
  const Eigen::Vector3d& deltaBeta() const { return beta_; }    // Δβ [m/s]
  const Rot3& deltaRotation() const { return dR_; }             // ΔR = R_{b_i b_j}
  /// Covariance of δ = [δα, δβ, δθ, δb_a, δb_g] (15×15).
  const Matrix15& covariance() const { return cov_; }
  /// ∂δ/∂δ_0 accumulated; its columns 9..14 hold the bias Jacobians.
  const Matrix15& jacobian() const { return jac_; }
  Eigen::Matrix3d dAlphaDba() const { return jac_.block<3, 3>(0, 9); }
  Eigen::Matrix3d dAlphaDbg() const { return jac_.block<3, 3>(0, 12); }
  Eigen::Matrix3d dBetaDba() const { return jac_.block<3, 3>(3, 9); }
  Eigen::Matrix3d dBetaDbg() const { return jac_.block<3, 3>(3, 12); }
  Eigen::Matrix3d dThetaDbg() const { return jac_.block<3, 3>(6, 12); }
  const std::vector<ImuSample>& samples() const { return samples_; }

  /// First-order bias correction (Forster eq. 44): the pre-integrated values for the biases
  /// bias = b̂ + δb, without re-integration.
  Eigen::Vector3d correctedAlpha(const Vector6& bias) const;
  Eigen::Vector3d correctedBeta(const Vector6& bias) const;
  Rot3 correctedRotation(const Vector6& bias) const;

  /// The state at t_j predicted from the state at t_i (for tests and initialization).
  void predict(const Eigen::Vector3d& p_i, const Rot3& R_i, const Eigen::Vector3d& v_i,
               const Vector6& bias, Eigen::Vector3d* p_j, Rot3* R_j, Eigen::Vector3d* v_j) const;

 private:
  void resetState();
  void integrateStep(const ImuSample& s0, const ImuSample& s1);

  std::shared_ptr<const ImuParams> params_;
  Vector6 bias_hat_;
  std::vector<ImuSample> samples_;
  double delta_t_ = 0.0;
  Eigen::Vector3d alpha_, beta_;
  Rot3 dR_;
  Matrix15 cov_, jac_;
};

}  // namespace imgiv::factors
