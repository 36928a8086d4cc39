#include "imgiv/gnss/position_clock_step.h"

#include <Eigen/Dense>

namespace imgiv::gnss {

Eigen::VectorXd positionClockStep(const std::vector<LinearizedPseudorange>& rows, int num_unknowns,
                                  Eigen::MatrixXd* H_out) {
  const int n = static_cast<int>(rows.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, num_unknowns);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    H.block<1, 3>(i, 0) = -rows[i].los.transpose() * rows[i].weight;
    H(i, rows[i].clock_column) = rows[i].weight;
    v(i) = rows[i].whitened_residual;
  }
  Eigen::VectorXd dx = H.colPivHouseholderQr().solve(v);
  if (H_out != nullptr) *H_out = std::move(H);
  return dx;
}

}  // namespace imgiv::gnss
