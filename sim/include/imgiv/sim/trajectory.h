#pragma once
// Trajectory: the true motion of the IMU (body) frame b in the world frame w, with exact
// derivatives. w is the local ENU frame at the scenario's origin (x east, y north, z up); the
// body frame is the IMU's own frame.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imgiv::sim {

struct TrajectoryState {
  double t_s = 0.0;                          // seconds from the scenario's start
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // IMU position [m]
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();  // dp/dt [m/s]
  Eigen::Vector3d a_w = Eigen::Vector3d::Zero();  // d²p/dt² [m/s²]
  Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();  // body -> world
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();   // angular rate of b w.r.t. w, in b [rad/s]

  Eigen::Quaterniond q_wb() const { return Eigen::Quaterniond(R_wb).normalized(); }
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// The state at t_s seconds from the start (0 <= t_s <= duration()).
  virtual TrajectoryState evaluate(double t_s) const = 0;
  virtual double duration() const = 0;
};

}  // namespace imgiv::sim
