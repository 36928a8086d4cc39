#pragma once
// SportsFieldTrajectory: a handheld rig carried around the 400 m track.
//
// Construction (all of it analytic in t, evaluated with Jet2):
//  * horizontal position: two quintic uniform B-splines x(t), y(t) whose control points sit on
//    the track's centre line at the distance walked s(t_k), offset sideways by a slow lateral
//    wander l(t_k) (two sinusoids, ±0.5 m); the walked distance comes from a speed profile that
//    is zero during the standstill, rises smoothly over ramp_s to walk_speed and varies by a
//    few per cent (a slow sinusoid), so the position is C⁴ and the rig is exactly still at the start;
//  * heading: a third B-spline through the track's tangent heading at the same control times,
//    plus "look around" sinusoids (natural heading changes) scaled by the walking envelope;
//  * head/hand motion: height bounce, pitch, roll and yaw sway at the step frequency, scaled by
//    the walking envelope e(t) (a fourth B-spline, 0 standing still, 1 walking).
// The carrier frame c (x forward, y left, z up) has ZYX Euler angles (ψ, θ, φ) in w;
// R_wb = R_wc · R_cb, with the fixed mounting R_cb chosen so that the camera looks forward,
// level: R_cb = R_c,cam · R_imu_camᵀ with R_c,cam = [-y_c, -z_c, x_c] (camera x right, y down,
// z forward). ω_b = R_cbᵀ ω_c, ω_c from the Euler rates (ZYX kinematics).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "imgiv/sim/sports_field_geometry.h"
#include "imgiv/sim/trajectory.h"
#include "imgiv/sim/uniform_bspline.h"

namespace imgiv::sim {

struct SportsFieldMotion {
  double duration_s = 1500.0;
  double standstill_s = 10.0;       // exactly still until at least this time
  double ramp_s = 4.0;              // speed ramp from 0 to walk_speed
  double walk_speed_mps = 1.5;
  double speed_variation = 0.06;    // relative amplitude of the slow speed change
  double knot_spacing_s = 0.5;      // of the B-splines
  double lateral_wander_m = 0.35;   // amplitude of each of the two lateral sinusoids
  double carry_height_m = 1.3;      // IMU height above the ground (w z = 0 is the ground)
  double step_frequency_hz = 1.8;
  double bounce_m = 0.02;           // vertical bounce amplitude at the step frequency
  double pitch_sway_rad = 0.026;    // 1.5°
  double roll_sway_rad = 0.035;     // 2°
  double yaw_sway_rad = 0.026;      // 1.5°
  double look_around_rad = 0.10;    // ≈6°, slow heading changes
  double pitch_offset_rad = 0.0;    // camera tilt (positive: nose down)
};

class SportsFieldTrajectory final : public Trajectory {
 public:
  /// R_imu_cam: the rig's camera-to-IMU rotation (for the mounting); seed: random phases.
  SportsFieldTrajectory(const SportsFieldGeometry& geometry, const SportsFieldMotion& motion,
                        const Eigen::Matrix3d& R_imu_cam, std::uint64_t seed);

  TrajectoryState evaluate(double t_s) const override;
  double duration() const override { return motion_.duration_s; }

  const SportsFieldGeometry& geometry() const { return geometry_; }
  const SportsFieldMotion& motion() const { return motion_; }
  const Eigen::Matrix3d& R_cb() const { return R_cb_; }
  /// Distance walked along the track by t (of the control-point profile) [m].
  double distanceWalked(double t_s) const;

 private:
  double speedAt(double t_s) const;

  SportsFieldGeometry geometry_;
  SportsFieldMotion motion_;
  Eigen::Matrix3d R_cb_;
  double phase_[8];
  std::vector<double> s_of_k_;
  UniformBSpline5 x_, y_, heading_, envelope_;
};

}  // namespace imgiv::sim
