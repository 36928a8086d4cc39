#include "imgiv/sim/sports_field_trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "imgiv/sim/handheld_carrier.h"
#include "imgiv/sim/random.h"

namespace imgiv::sim {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Smooth step 0 -> 1 on [0, 1] with zero first and second derivatives at both ends.
double smoothStep5(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
}  // namespace

SportsFieldTrajectory::SportsFieldTrajectory(const SportsFieldGeometry& geometry,
                                             const SportsFieldMotion& motion,
                                             const Eigen::Matrix3d& R_imu_cam, std::uint64_t seed)
    : geometry_(geometry), motion_(motion) {
  if (!(motion_.duration_s > 0.0)) throw std::invalid_argument("SportsFieldTrajectory: duration must be > 0");
  R_cb_ = handheldMounting(R_imu_cam);  // camera forward and level in the carrier frame

  Rng rng = makeRng(seed, RngStream::kTrajectory);
  for (double& ph : phase_) ph = rng.uniform(0.0, kTwoPi);

  const double dt = motion_.knot_spacing_s;
  // The motion must not start before standstill_s: a segment depends on the control points
  // up to 2.5 knots after it, so the walked distance starts growing 3 knots after standstill_s.
  const int n = static_cast<int>(std::ceil(motion_.duration_s / dt)) + 8;
  std::vector<double> xs(n), ys(n), hs(n), es(n);
  s_of_k_.assign(n, 0.0);
  // Walked distance: integrate the speed profile with a fine trapezoid rule (it only places
  // control points; the derivatives come from the spline itself).
  // Each control point takes the track's value half a knot before its centre: a placement (the
  // spline smooths the track either way) that every simulated sports-field dataset depends on.
  const auto placement_time = [dt](int k) { return UniformBSpline5::controlTime(k, dt) - 0.5 * dt; };
  double s = 0.0, t_prev = placement_time(0);
  double v_prev = speedAt(t_prev);
  for (int k = 0; k < n; ++k) {
    const double tk = placement_time(k);
    const int sub = 20;
    for (int j = 1; j <= sub && k > 0; ++j) {
      const double t = t_prev + (tk - t_prev) * j / sub;
      const double v = speedAt(t);
      s += 0.5 * (v + v_prev) * (tk - t_prev) / sub;
      v_prev = v;
    }
    t_prev = tk;
    s_of_k_[k] = s;
    const double e = std::min(1.0, speedAt(tk) / motion_.walk_speed_mps);
    const TrackPoint tp = geometry_.pointAt(s);
    const double lateral = e * motion_.lateral_wander_m *
                           (std::sin(kTwoPi * s / 57.0 + phase_[0]) + std::sin(kTwoPi * s / 133.0 + phase_[1]));
    const Eigen::Vector2d xy = tp.xy + lateral * tp.inward;
    xs[k] = xy.x();
    ys[k] = xy.y();
    hs[k] = tp.heading_rad;
    es[k] = e;
  }
  x_ = UniformBSpline5(dt, xs);
  y_ = UniformBSpline5(dt, ys);
  heading_ = UniformBSpline5(dt, hs);
  envelope_ = UniformBSpline5(dt, es);
}

double SportsFieldTrajectory::speedAt(double t_s) const {
  const double start = motion_.standstill_s + 3.0 * motion_.knot_spacing_s;
  const double ramp = smoothStep5((t_s - start) / motion_.ramp_s);
  const double variation = 1.0 + motion_.speed_variation * std::sin(kTwoPi * t_s / 71.0 + phase_[2]);
  return motion_.walk_speed_mps * ramp * variation;
}

double SportsFieldTrajectory::distanceWalked(double t_s) const {
  const double dt = motion_.knot_spacing_s;
  const double u = t_s / dt + 2.5;
  const int k = std::clamp(static_cast<int>(std::floor(u)), 0, static_cast<int>(s_of_k_.size()) - 2);
  const double f = u - k;
  return s_of_k_[k] * (1.0 - f) + s_of_k_[k + 1] * f;
}

TrajectoryState SportsFieldTrajectory::evaluate(double t_s) const {
  const Jet2 t = Jet2::variable(t_s);
  const Jet2 e = envelope_.evaluate(t_s);
  const double fs = motion_.step_frequency_hz;
  const Jet2 x = x_.evaluate(t_s);
  const Jet2 y = y_.evaluate(t_s);
  const Jet2 z = motion_.carry_height_m + e * motion_.bounce_m * sin(kTwoPi * fs * t + phase_[3]);

  // Carrier attitude, ZYX Euler angles.
  const Jet2 yaw = heading_.evaluate(t_s) +
                   e * (motion_.look_around_rad * (0.6 * sin(kTwoPi * t / 13.0 + phase_[4]) +
                                                   0.4 * sin(kTwoPi * t / 29.0 + phase_[5])) +
                        motion_.yaw_sway_rad * sin(std::numbers::pi * fs * t + phase_[6]));
  const Jet2 pitch = motion_.pitch_offset_rad +
                     e * (motion_.pitch_sway_rad * sin(kTwoPi * fs * t + phase_[3] + 0.5) +
                          0.5 * motion_.pitch_sway_rad * sin(kTwoPi * t / 17.0 + phase_[7]));
  const Jet2 roll = e * motion_.roll_sway_rad * sin(std::numbers::pi * fs * t + phase_[6] + 1.0);

  return carrierState(t_s, x, y, z, yaw, pitch, roll, R_cb_);
}

}  // namespace imgiv::sim
