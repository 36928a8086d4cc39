#pragma once
// The handheld rig's carrier frame c (x forward, y left, z up), shared by the sports-field and
// the replay trajectories: the fixed mounting R_cb that makes the camera look forward and level,
// and the body state from the carrier's position and ZYX Euler angles (ψ yaw, θ pitch, φ roll),
// each a Jet2 of time: R_wb = R_wc · R_cb, ω_b = R_cbᵀ ω_c with
// ω_c = [φ' − ψ' sinθ, θ' cosφ + ψ' sinφ cosθ, −θ' sinφ + ψ' cosφ cosθ].
#include <Eigen/Core>

#include "imgiv/sim/jet2.h"
#include "imgiv/sim/trajectory.h"

namespace imgiv::sim {

/// R_cb = R_c,cam · R_imu_camᵀ with R_c,cam = [−y_c, −z_c, x_c] (camera x right, y down, z forward).
Eigen::Matrix3d handheldMounting(const Eigen::Matrix3d& R_imu_cam);

TrajectoryState carrierState(double t_s, const Jet2& x, const Jet2& y, const Jet2& z, const Jet2& yaw,
                             const Jet2& pitch, const Jet2& roll, const Eigen::Matrix3d& R_cb);

}  // namespace imgiv::sim
