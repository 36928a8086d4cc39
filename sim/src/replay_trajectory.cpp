#include "imgiv/sim/replay_trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "imgiv/sim/handheld_carrier.h"
#include "imgiv/sim/random.h"

namespace imgiv::sim {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kKnotSpacingS = 1.0;
constexpr double kMovingSpeedMps = 0.2;

// Sway of a rig held still: amplitudes and frequencies.
constexpr double kSwayPositionM = 0.003;
constexpr double kSwayAttitudeRad = 0.005;  // ≈0.3°

Eigen::Vector3d interpolate(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p, double tq) {
  if (tq <= t.front()) return p.front();
  if (tq >= t.back()) return p.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tq) - t.begin());
  const double s = (tq - t[i - 1]) / (t[i] - t[i - 1]);
  return (1.0 - s) * p[i - 1] + s * p[i];
}
}  // namespace

ReplayTrajectory ReplayTrajectory::standing(const Eigen::Vector3d& p_w, double yaw_rad, StaticMotion motion,
                                            double duration_s, const Eigen::Matrix3d& R_imu_cam, std::uint64_t seed) {
  if (!(duration_s > 0.0)) throw std::invalid_argument("ReplayTrajectory: duration must be > 0");
  ReplayTrajectory r;
  r.static_ = true;
  r.duration_s_ = duration_s;
  r.R_cb_ = handheldMounting(R_imu_cam);
  r.p_static_ = p_w;
  r.yaw_static_ = yaw_rad;
  r.sway_ = motion == StaticMotion::kSway ? 1.0 : 0.0;
  Rng rng = makeRng(seed, RngStream::kTrajectory);
  for (double& ph : r.phase_) ph = rng.uniform(0.0, kTwoPi);
  return r;
}

ReplayTrajectory ReplayTrajectory::fitted(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& p_w,
                                          double duration_s, const Eigen::Matrix3d& R_imu_cam) {
  if (t_s.size() < 2 || t_s.size() != p_w.size()) throw std::invalid_argument("ReplayTrajectory: at least two truth fixes");
  if (t_s.front() > 1e-6 || t_s.back() < duration_s - 1e-6)
    throw std::invalid_argument("ReplayTrajectory: the truth does not cover the replayed span");
  ReplayTrajectory r;
  r.static_ = false;
  r.duration_s_ = duration_s;
  r.R_cb_ = handheldMounting(R_imu_cam);
  const double dt = kKnotSpacingS;
  const int n = static_cast<int>(std::ceil(duration_s / dt)) + 8;
  std::vector<double> xs(n), ys(n), zs(n), hs(n);
  std::vector<bool> moving(n, false);
  for (int k = 0; k < n; ++k) {
    const double tk = UniformBSpline5::controlTime(k, dt);
    const Eigen::Vector3d p = interpolate(t_s, p_w, tk);
    xs[k] = p.x();
    ys[k] = p.y();
    zs[k] = p.z();
    const Eigen::Vector3d v = (interpolate(t_s, p_w, tk + 0.5 * dt) - interpolate(t_s, p_w, tk - 0.5 * dt)) / dt;
    moving[k] = v.head<2>().norm() > kMovingSpeedMps;
    hs[k] = std::atan2(v.y(), v.x());
  }
  // Hold the heading while still; before the first motion, the first moving heading.
  const auto first = std::find(moving.begin(), moving.end(), true);
  double held = first == moving.end() ? 0.0 : hs[first - moving.begin()];
  for (int k = 0; k < n; ++k) {
    if (!moving[k]) {
      hs[k] = held;
      continue;
    }
    if (k > 0) hs[k] = hs[k - 1] + std::remainder(hs[k] - hs[k - 1], kTwoPi);  // unwrap
    held = hs[k];
  }
  r.x_ = UniformBSpline5(dt, xs);
  r.y_ = UniformBSpline5(dt, ys);
  r.z_ = UniformBSpline5(dt, zs);
  r.heading_ = UniformBSpline5(dt, hs);
  return r;
}

TrajectoryState ReplayTrajectory::evaluate(double t_s) const {
  if (!static_)
    return carrierState(t_s, x_.evaluate(t_s), y_.evaluate(t_s), z_.evaluate(t_s), heading_.evaluate(t_s), Jet2(0.0),
                        Jet2(0.0), R_cb_);
  const Jet2 t = Jet2::variable(t_s);
  const double a = sway_ * kSwayPositionM, b = sway_ * kSwayAttitudeRad;
  const Jet2 x = p_static_.x() + a * sin(kTwoPi * 0.13 * t + phase_[0]);
  const Jet2 y = p_static_.y() + a * sin(kTwoPi * 0.17 * t + phase_[1]);
  const Jet2 z = p_static_.z() + a * sin(kTwoPi * 0.23 * t + phase_[2]);
  const Jet2 yaw = yaw_static_ + b * sin(kTwoPi * 0.11 * t + phase_[3]);
  const Jet2 pitch = b * sin(kTwoPi * 0.31 * t + phase_[4]);
  const Jet2 roll = b * sin(kTwoPi * 0.67 * t + phase_[5]);
  return carrierState(t_s, x, y, z, yaw, pitch, roll, R_cb_);
}

}  // namespace imgiv::sim
