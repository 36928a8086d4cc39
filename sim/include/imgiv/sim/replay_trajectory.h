#pragma once
// ReplayTrajectory: the rig's motion along a replayed recording's truth (`imgiv simulate
// --replay-gnss`), in the w frame of the replay, carried as the sports-field rig is (carrier
// frame x forward, y left, z up; handheld_carrier.h).
//  * static: the IMU stands at p_static with the carrier's yaw fixed; with sway, the small
//    motion of a person holding the rig still (a few millimetres in position, a few tenths of a
//    degree in attitude, sinusoids of 0.1–0.7 Hz with random phases), rigid: exactly still;
//  * moving: quintic uniform B-splines (uniform_bspline.h, the sports-field trajectory's) whose
//    control points are the truth, linearly interpolated, at the control times, knot spacing
//    1 s: the spline smooths the fixes (it does not pass through them; its error is of the
//    order of the truth's curvature times Δ²/4); the heading is a B-spline through the
//    direction of the truth's velocity at the control times (unwrapped; held where the speed
//    is below 0.2 m/s; the first moving heading before the rig first moves); pitch and roll 0.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "imgiv/sim/trajectory.h"
#include "imgiv/sim/uniform_bspline.h"

namespace imgiv::sim {

enum class StaticMotion { kSway, kRigid };

class ReplayTrajectory final : public Trajectory {
 public:
  /// A static rig at p_w with the carrier's heading yaw_rad (from x east, counter-clockwise).
  static ReplayTrajectory standing(const Eigen::Vector3d& p_w, double yaw_rad, StaticMotion motion,
                                   double duration_s, const Eigen::Matrix3d& R_imu_cam, std::uint64_t seed);
  /// Fitted to truth positions p_w at times t_s (seconds from the start, increasing, covering
  /// [0, duration_s]).
  static ReplayTrajectory fitted(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& p_w,
                                 double duration_s, const Eigen::Matrix3d& R_imu_cam);

  TrajectoryState evaluate(double t_s) const override;
  double duration() const override { return duration_s_; }

 private:
  ReplayTrajectory() = default;

  bool static_ = true;
  double duration_s_ = 0.0;
  Eigen::Matrix3d R_cb_ = Eigen::Matrix3d::Identity();
  // static
  Eigen::Vector3d p_static_ = Eigen::Vector3d::Zero();
  double yaw_static_ = 0.0;
  double sway_ = 0.0;  // 1 with sway, 0 rigid
  double phase_[6] = {0, 0, 0, 0, 0, 0};
  // moving
  UniformBSpline5 x_, y_, z_, heading_;
};

}  // namespace imgiv::sim
