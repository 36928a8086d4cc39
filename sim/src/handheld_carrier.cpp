#include "imgiv/sim/handheld_carrier.h"

#include <cmath>

#include <Eigen/Geometry>

namespace imgiv::sim {

Eigen::Matrix3d handheldMounting(const Eigen::Matrix3d& R_imu_cam) {
  Eigen::Matrix3d R_c_cam;
  R_c_cam.col(0) = -Eigen::Vector3d::UnitY();
  R_c_cam.col(1) = -Eigen::Vector3d::UnitZ();
  R_c_cam.col(2) = Eigen::Vector3d::UnitX();
  // Re-orthonormalized: R_imu_cam from a calibration file is orthonormal to ~1e-9 only.
  return Eigen::Quaterniond(R_c_cam * R_imu_cam.transpose()).normalized().toRotationMatrix();
}

TrajectoryState carrierState(double t_s, const Jet2& x, const Jet2& y, const Jet2& z, const Jet2& yaw,
                             const Jet2& pitch, const Jet2& roll, const Eigen::Matrix3d& R_cb) {
  TrajectoryState st;
  st.t_s = t_s;
  st.p_w = {x.v, y.v, z.v};
  st.v_w = {x.d, y.d, z.d};
  st.a_w = {x.dd, y.dd, z.dd};
  const double cy = std::cos(yaw.v), sy = std::sin(yaw.v);
  const double cp = std::cos(pitch.v), sp = std::sin(pitch.v);
  const double cr = std::cos(roll.v), sr = std::sin(roll.v);
  Eigen::Matrix3d R_wc;
  R_wc << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,      //
      -sp, cp * sr, cp * cr;
  const Eigen::Vector3d omega_c(roll.d - yaw.d * sp, pitch.d * cr + yaw.d * sr * cp,
                                -pitch.d * sr + yaw.d * cr * cp);
  st.R_wb = R_wc * R_cb;
  st.omega_b = R_cb.transpose() * omega_c;
  return st;
}

}  // namespace imgiv::sim
