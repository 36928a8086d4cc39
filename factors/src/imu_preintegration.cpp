#include "imgiv/factors/imu_preintegration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "imgiv/core/so3_jacobians.h"
#include "imu_step_terms.h"

namespace imgiv::factors {

ImuSample ImuSample::interpolate(const ImuSample& a, const ImuSample& b, double t) {
  const double span = b.t_s - a.t_s;
  const double s = span > 0.0 ? (t - a.t_s) / span : 0.0;
  return ImuSample{t, (1.0 - s) * a.acc + s * b.acc, (1.0 - s) * a.gyr + s * b.gyr};
}

ImuPreintegration::ImuPreintegration(std::shared_ptr<const ImuParams> params,
                                     const Vector6& bias_hat)
    : params_(std::move(params)), bias_hat_(bias_hat) {
  if (!params_) throw std::invalid_argument("ImuPreintegration: params must not be null");
  resetState();
}

void ImuPreintegration::resetState() {
  delta_t_ = 0.0;
  alpha_.setZero();
  beta_.setZero();
  dR_ = Rot3::Identity();
  cov_.setZero();
  jac_.setIdentity();
}

void ImuPreintegration::addSample(const ImuSample& sample) {
  if (!samples_.empty()) {
    const ImuSample& prev = samples_.back();
    if (!(sample.t_s > prev.t_s))
      throw std::invalid_argument("ImuPreintegration::addSample: time " +
                                  std::to_string(sample.t_s) + " s does not follow " +
                                  std::to_string(prev.t_s) + " s");
    integrateStep(prev, sample);
  }
  samples_.push_back(sample);
}

namespace {
constexpr double kMinGap = 1e-4;  // [s]: a sample this close to an end gives way to the interpolated one
}  // namespace

void ImuPreintegration::checkCovers(const std::vector<ImuSample>& stream, double t_i, double t_j) {
  if (!(t_j > t_i))
    throw std::invalid_argument("ImuPreintegration::addSamplesBetween: t_j = " +
                                std::to_string(t_j) + " s is not after t_i = " +
                                std::to_string(t_i) + " s");
  if (stream.size() < 2 || stream.front().t_s > t_i || stream.back().t_s < t_j)
    throw std::invalid_argument(
        "ImuPreintegration::addSamplesBetween: the IMU stream does not cover [" +
        std::to_string(t_i) + ", " + std::to_string(t_j) + "] s");
}

void ImuPreintegration::addSamplesBetween(const std::vector<ImuSample>& stream, double t_i,
                                          double t_j) {
  if (!samples_.empty())
    throw std::invalid_argument("ImuPreintegration::addSamplesBetween: already holds samples");
  checkCovers(stream, t_i, t_j);
  addStartSample(stream, t_i);
  addInnerSamples(stream, t_i, t_j);
  addEndSample(stream, t_j);
}

namespace {
// The stream interpolated at t: between the first sample at or after t (the last one when t is
// its stamp) and its predecessor.
ImuSample streamAt(const std::vector<ImuSample>& stream, double t) {
  auto it = std::lower_bound(stream.begin(), stream.end(), t, [](const ImuSample& s, double x) { return s.t_s < x; });
  std::size_t k = static_cast<std::size_t>(it - stream.begin());
  if (k == stream.size()) k = stream.size() - 1;
  if (k == 0) k = 1;
  return ImuSample::interpolate(stream[k - 1], stream[k], t);
}
}  // namespace

void ImuPreintegration::addStartSample(const std::vector<ImuSample>& stream, double t_i) {
  addSample(streamAt(stream, t_i));
}

void ImuPreintegration::addInnerSamples(const std::vector<ImuSample>& stream, double t_i, double t_j) {
  const double after = samples_.empty() ? t_i : samples_.back().t_s;
  auto it = std::upper_bound(stream.begin(), stream.end(), after,
                             [](double t, const ImuSample& s) { return t < s.t_s; });
  for (; it != stream.end() && it->t_s < t_j; ++it)
    if (it->t_s > t_i + kMinGap && it->t_s < t_j - kMinGap) addSample(*it);
}

void ImuPreintegration::addEndSample(const std::vector<ImuSample>& stream, double t_j) {
  // No sample of the stream inside (the interval lies in a gap of it): one interpolated at the
  // middle too, so that the interval has two steps (one would leave δα and δβ one noise).
  if (samples_.size() == 1) addSample(streamAt(stream, 0.5 * (samples_.front().t_s + t_j)));
  addSample(streamAt(stream, t_j));
}

void ImuPreintegration::reintegrate(const Vector6& bias_hat) {
  bias_hat_ = bias_hat;
  resetState();
  for (std::size_t k = 1; k < samples_.size(); ++k) integrateStep(samples_[k - 1], samples_[k]);
}

bool ImuPreintegration::needsReintegration(const Vector6& bias) const {
  return (bias.head<3>() - bias_hat_.head<3>()).norm() > params_->accel_bias_reintegration_threshold ||
         (bias.tail<3>() - bias_hat_.tail<3>()).norm() > params_->gyro_bias_reintegration_threshold;
}

// One mid-point step and its linearization (derivation in the header; indices
// α 0, β 3, θ 6, b_a 9, b_g 12).
void ImuPreintegration::integrateStep(const ImuSample& s0, const ImuSample& s1) {
  const detail::ImuStepTerms st = detail::imuStepTerms(dR_, bias_hat_, s0, s1);
  const double dt = st.dt;
  const Eigen::Matrix3d& A_theta = st.A_theta;
  const Eigen::Matrix3d& R_bar = st.R_bar;
  const Eigen::Matrix3d& A_bg = st.A_bg;
  const Eigen::Matrix3d& Jr = st.Jr;
  const Eigen::Matrix3d& dRt = st.dRt;
  const Eigen::Vector3d& acc = st.acc;

  // F = I except in the α, β, θ rows (indices α 0, β 3, θ 6, b_a 9, b_g 12):
  //   α: [I, δt I, ½δt² A_θ, −½δt² R̄, ½δt² A_bg],  β: [0, I, δt A_θ, −δt R̄, δt A_bg],
  //   θ: [0, 0, ΔR_kᵀ, 0, −J_r δt],
  // and the noise input G (columns n_a, n_g, n_ba, n_bg) is nonzero in the α, β, θ rows for
  // n_a, n_g and the identity for the bias walks. P ← F P Fᵀ + G Q Gᵀ and J ← F J are formed
  // block by block from these (a dense 15 × 15 product costs 10× the arithmetic, and at this
  // size Eigen's blocked GEMM adds its packing on top: 49 k instructions a step before).
  const Eigen::Matrix3d F_a_th = 0.5 * dt * dt * A_theta, F_a_ba = -0.5 * dt * dt * R_bar,
                        F_a_bg = 0.5 * dt * dt * A_bg;
  const Eigen::Matrix3d F_b_th = dt * A_theta, F_b_ba = -dt * R_bar, F_b_bg = dt * A_bg;
  const Eigen::Matrix3d F_th_bg = -Jr * dt;
  // Rows α, β, θ of F X (the other rows of F X are those of X).
  auto leftMultiplyRows = [&](const Matrix15& X, Matrix15& out) {
    out.middleRows<3>(0) = X.middleRows<3>(0) + dt * X.middleRows<3>(3) + F_a_th.lazyProduct(X.middleRows<3>(6)) +
                           F_a_ba.lazyProduct(X.middleRows<3>(9)) + F_a_bg.lazyProduct(X.middleRows<3>(12));
    out.middleRows<3>(3) = X.middleRows<3>(3) + F_b_th.lazyProduct(X.middleRows<3>(6)) +
                           F_b_ba.lazyProduct(X.middleRows<3>(9)) + F_b_bg.lazyProduct(X.middleRows<3>(12));
    out.middleRows<3>(6) = dRt.lazyProduct(X.middleRows<3>(6)) + F_th_bg.lazyProduct(X.middleRows<3>(12));
    out.bottomRows<6>() = X.bottomRows<6>();
  };
  Matrix15 FP, P;
  leftMultiplyRows(cov_, FP);
  // (F P) Fᵀ: columns α, β, θ combine the columns of F P; the bias columns are those of F P.
  P.middleCols<3>(0) = FP.middleCols<3>(0) + dt * FP.middleCols<3>(3) + FP.middleCols<3>(6).lazyProduct(F_a_th.transpose()) +
                       FP.middleCols<3>(9).lazyProduct(F_a_ba.transpose()) +
                       FP.middleCols<3>(12).lazyProduct(F_a_bg.transpose());
  P.middleCols<3>(3) = FP.middleCols<3>(3) + FP.middleCols<3>(6).lazyProduct(F_b_th.transpose()) +
                       FP.middleCols<3>(9).lazyProduct(F_b_ba.transpose()) +
                       FP.middleCols<3>(12).lazyProduct(F_b_bg.transpose());
  P.middleCols<3>(6) = FP.middleCols<3>(6).lazyProduct(dRt.transpose()) + FP.middleCols<3>(12).lazyProduct(F_th_bg.transpose());
  P.rightCols<6>() = FP.rightCols<6>();

  // G Q Gᵀ, Q = diag(q_a I, q_g I, q_ba I, q_bg I) (continuous densities → discrete: white
  // noise σ²/δt per sample, random walk σ² δt): U, V the n_a and n_g columns of G's α β θ rows.
  const ImuParams& p = *params_;
  const bool gap = dt > p.max_sample_interval_s;  // the motion inside unknown (ImuParams)
  const double q_a = p.accel_noise_density * p.accel_noise_density / dt + (gap ? p.gap_accel_sigma * p.gap_accel_sigma : 0.0);
  const double q_g = p.gyro_noise_density * p.gyro_noise_density / dt + (gap ? p.gap_gyro_sigma * p.gap_gyro_sigma : 0.0);
  const double q_ba = p.accel_random_walk * p.accel_random_walk * dt;
  const double q_bg = p.gyro_random_walk * p.gyro_random_walk * dt;
  Eigen::Matrix<double, 9, 3> U, V;
  U << F_a_ba, F_b_ba, Eigen::Matrix3d::Zero();
  V << F_a_bg, F_b_bg, F_th_bg;
  P.topLeftCorner<9, 9>() += q_a * U.lazyProduct(U.transpose()) + q_g * V.lazyProduct(V.transpose());
  P.diagonal().segment<3>(9).array() += q_ba;
  P.diagonal().segment<3>(12).array() += q_bg;
  cov_ = 0.5 * (P + P.transpose());

  Matrix15 FJ;
  leftMultiplyRows(jac_, FJ);
  jac_ = FJ;

  alpha_ += beta_ * dt + 0.5 * acc * dt * dt;
  beta_ += acc * dt;
  dR_ = st.R1rot;
  delta_t_ += dt;
}

Eigen::Vector3d ImuPreintegration::correctedAlpha(const Vector6& bias) const {
  const Vector6 db = bias - bias_hat_;
  return alpha_ + dAlphaDba() * db.head<3>() + dAlphaDbg() * db.tail<3>();
}

Eigen::Vector3d ImuPreintegration::correctedBeta(const Vector6& bias) const {
  const Vector6 db = bias - bias_hat_;
  return beta_ + dBetaDba() * db.head<3>() + dBetaDbg() * db.tail<3>();
}

Rot3 ImuPreintegration::correctedRotation(const Vector6& bias) const {
  const Vector6 db = bias - bias_hat_;
  return dR_ * Rot3::Exp(dThetaDbg() * db.tail<3>());
}

void ImuPreintegration::predict(const Eigen::Vector3d& p_i, const Rot3& R_i,
                                const Eigen::Vector3d& v_i, const Vector6& bias,
                                Eigen::Vector3d* p_j, Rot3* R_j, Eigen::Vector3d* v_j) const {
  const Eigen::Vector3d& g = params_->gravity_w;
  const double T = delta_t_;
  if (p_j) *p_j = p_i + v_i * T + 0.5 * g * T * T + R_i * correctedAlpha(bias);
  if (v_j) *v_j = v_i + g * T + R_i * correctedBeta(bias);
  if (R_j) *R_j = R_i * correctedRotation(bias);
}

}  // namespace imgiv::factors
