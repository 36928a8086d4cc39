#pragma once
// A smooth analytic body trajectory for the IMU tests: position sinusoids and Z-Y-X Euler
// angles in closed form, with their exact derivatives, so that the ideal IMU outputs
// (specific force in b, angular rate in b) are known without any numerical integration.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imgiv::testing {

struct TrajectoryPoint {
  Eigen::Vector3d p, v, a;  // w frame
  Eigen::Matrix3d R;        // body → w
  Eigen::Vector3d omega_b;  // angular rate in b
};

class SyntheticTrajectory {
 public:
  TrajectoryPoint at(double t) const {
    TrajectoryPoint s;
    s.p << 3.0 * std::sin(0.8 * t), 2.0 * std::cos(0.6 * t) - 2.0, 0.5 * std::sin(1.3 * t);
    s.v << 2.4 * std::cos(0.8 * t), -1.2 * std::sin(0.6 * t), 0.65 * std::cos(1.3 * t);
    s.a << -1.92 * std::sin(0.8 * t), -0.72 * std::cos(0.6 * t), -0.845 * std::sin(1.3 * t);
    const double yaw = 0.3 + 0.9 * std::sin(0.7 * t), dyaw = 0.63 * std::cos(0.7 * t);
    const double pitch = 0.2 * std::sin(1.1 * t), dpitch = 0.22 * std::cos(1.1 * t);
    const double roll = 0.25 * std::cos(0.9 * t), droll = -0.225 * std::sin(0.9 * t);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
    s.R = Rz * Ry * Rx;
    // ω_b = vee(Rᵀ Ṙ) = Rxᵀ Ryᵀ ψ̇ e_z + Rxᵀ θ̇ e_y + φ̇ e_x.
    s.omega_b = Rx.transpose() * Ry.transpose() * Eigen::Vector3d(0, 0, dyaw) +
                Rx.transpose() * Eigen::Vector3d(0, dpitch, 0) + Eigen::Vector3d(droll, 0, 0);
    return s;
  }
  /// Ideal accelerometer output (specific force in b) for gravity g_w.
  Eigen::Vector3d specificForce(double t, const Eigen::Vector3d& g_w) const {
    const TrajectoryPoint s = at(t);
    return s.R.transpose() * (s.a - g_w);
  }
};

}  // namespace imgiv::testing
