#include "imgiv/estimator/initializer.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "local_frames.h"

namespace imgiv::estimator {

namespace {
constexpr double kStillAccel = 0.3;  // m/s², ~10σ of one 200 Hz sample of the sim's IMU
constexpr double kStillGyro = 0.05;  // rad/s
constexpr int kMinStillSamples = 20;

// At rest the specific force is R_wbᵀ (0, 0, g): R_wb takes its direction to +z (yaw free).
Rot3 levelled(const Eigen::Vector3d& acc_mean) {
  return Rot3(Eigen::Matrix3d(Eigen::Quaterniond::FromTwoVectors(acc_mean.normalized(), Eigen::Vector3d::UnitZ())));
}
}  // namespace

EpochResult notInitializedResult(double t, const std::string& reason) {
  EpochResult r;
  r.t_s = t;
  r.status = EpochStatus::kNotInitialized;
  r.reason = reason;
  return r;
}

Initializer::Initializer(InitializerOptions options)
    : opt_(std::move(options)),
      first_t_(std::numeric_limits<double>::quiet_NaN()),
      last_t_(std::numeric_limits<double>::quiet_NaN()) {}

void Initializer::addImu(const factors::ImuSample* previous, const factors::ImuSample& s) {
  if (!previous) first_t_ = s.t_s;
  last_t_ = s.t_s;
  if (!moving_) updateStandstill(previous, s);
  else if (attitude_ready_ && previous) propagate(*previous, s);
}

void Initializer::updateStandstill(const factors::ImuSample* previous, const factors::ImuSample& s) {
  if (still_count_ >= kMinStillSamples) {
    const Eigen::Vector3d a_mean = acc_sum_ / still_count_, w_mean = gyr_sum_ / still_count_;
    if ((s.acc - a_mean).norm() > kStillAccel || (s.gyr - w_mean).norm() > kStillGyro) {
      moving_ = true;
      if (previous->t_s - first_t_ < opt_.min_standstill_s) return;  // too short: no attitude
      R_wb_ = levelled(a_mean);
      gyro_bias_ = w_mean;
      const double g = opt_.gravity_magnitude > 0.0 ? opt_.gravity_magnitude : a_mean.norm();
      gravity_w_ = Eigen::Vector3d(0.0, 0.0, -g);
      v_w_.setZero();
      attitude_ready_ = true;
      propagate(*previous, s);
      return;
    }
  }
  acc_sum_ += s.acc;
  gyr_sum_ += s.gyr;
  ++still_count_;
}

void Initializer::propagate(const factors::ImuSample& s0, const factors::ImuSample& s1) {
  const double dt = s1.t_s - s0.t_s;
  const Eigen::Vector3d w = 0.5 * (s0.gyr + s1.gyr) - gyro_bias_;
  const Rot3 R1 = R_wb_ * Rot3::Exp(w * dt);
  const Eigen::Vector3d a = 0.5 * (R_wb_.matrix() * s0.acc + R1.matrix() * s1.acc) + gravity_w_;
  v_w_ += a * dt;
  R_wb_ = R1;
}

std::optional<Alignment> Initializer::tryAlign(double t, const std::vector<factors::SatelliteMeasurement>& meas,
                                               EpochResult& r) {
  const SnapshotSolution snap = solveSnapshot(meas, last_fix_.value_or(Eigen::Vector3d::Zero()));
  r = notInitializedResult(t, "too few satellites for a snapshot fix");
  if (!snap.valid) return std::nullopt;
  last_fix_ = snap.position_ecef;
  r.reason.clear();
  r.has_position = true;
  r.position_ecef = snap.position_ecef;
  const Eigen::Vector3d origin = opt_.enu_origin_ecef.value_or(snap.position_ecef);
  const Eigen::Matrix3d Rne = ecefToEnu(origin);
  r.position_enu = Rne * (snap.position_ecef - origin);
  r.covariance_enu = Rne * snap.covariance_ecef * Rne.transpose();
  r.satellites = snap.used;
  if (!moving_) { r.reason = "standstill: yaw unobservable"; return heldAlignment(snap); }
  if (!attitude_ready_) { r.reason = "no standstill at the start: cannot level"; return std::nullopt; }
  if (!snap.velocity_valid) { r.reason = "moving: no Doppler velocity for yaw"; return heldAlignment(snap); }
  const Eigen::Vector3d v_enu = ecefToEnu(snap.position_ecef) * snap.velocity_ecef;
  const double s_gnss = v_enu.head<2>().norm(), s_imu = v_w_.head<2>().norm();
  if (s_gnss < opt_.yaw_init_speed_mps || s_imu < opt_.yaw_init_speed_mps) {
    r.reason = "moving: waiting for speed to align yaw";
    return heldAlignment(snap);
  }
  const double heading = std::atan2(v_enu.y(), v_enu.x()) - std::atan2(v_w_.y(), v_w_.x());
  const Eigen::Matrix3d Rz = rz(heading);
  Alignment a;
  a.snapshot = snap;
  a.R_wb = Rot3(Eigen::Matrix3d(Rz * R_wb_.matrix()));
  a.v_w = Rz * v_w_;
  a.gyro_bias = gyro_bias_;
  a.gravity_w = gravity_w_;
  return a;
}

std::optional<Alignment> Initializer::heldAlignment(const SnapshotSolution& snap) const {
  if (!opt_.hold_yaw) return std::nullopt;
  Alignment a;
  a.snapshot = snap;
  a.yaw_held = true;
  if (attitude_ready_) {  // moving after the standstill: the strapdown state
    a.R_wb = R_wb_;
    a.v_w = v_w_;
    a.gyro_bias = gyro_bias_;
    a.gravity_w = gravity_w_;
    return a;
  }
  if (moving_ || still_count_ < kMinStillSamples || last_t_ - first_t_ < opt_.min_standstill_s) return std::nullopt;
  const Eigen::Vector3d a_mean = acc_sum_ / still_count_;
  a.R_wb = levelled(a_mean);
  a.gyro_bias = gyr_sum_ / still_count_;
  a.gravity_w = Eigen::Vector3d(0.0, 0.0, -(opt_.gravity_magnitude > 0.0 ? opt_.gravity_magnitude : a_mean.norm()));
  return a;
}

}  // namespace imgiv::estimator
