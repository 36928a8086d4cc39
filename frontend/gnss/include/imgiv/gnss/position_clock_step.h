#pragma once
// The Gauss-Newton step of a snapshot position and receiver-clock fix from pseudoranges
// linearized at the current estimate x = [p (ECEF); one clock per group] (the model of spp.h):
//   w_i (z_i − h_i(x)) = w_i [−u_iᵀ  e_c(i)ᵀ] dx,
// u_i the unit line of sight receiver → satellite, c(i) the column of the measurement's clock.
// Both SPP and the estimator's initial snapshot (estimator/snapshot_solution.h) solve it.
#include <vector>

#include <Eigen/Core>

namespace imgiv::gnss {

struct LinearizedPseudorange {
  Eigen::Vector3d los = Eigen::Vector3d::Zero();  // u_i, receiver → satellite
  int clock_column = 3;                           // c(i), ≥ 3
  double weight = 1.0;                            // w_i = 1 / σ_i [1/m]
  double whitened_residual = 0.0;                 // w_i (z_i − h_i(x))
};

/// dx of the whitened rows by column-pivoting QR (least squares when redundant); the whitened
/// Jacobian into H when given. num_unknowns: 3 + the number of clock columns.
Eigen::VectorXd positionClockStep(const std::vector<LinearizedPseudorange>& rows, int num_unknowns,
                                  Eigen::MatrixXd* H = nullptr);

}  // namespace imgiv::gnss
