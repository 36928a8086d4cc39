#pragma once
// RAIM building blocks on a whitened linear model y_w = G x + e, e ~ N(0, I):
//   test statistic  T = |y_w - G x_hat|^2 ~ chi2(n - m) fault-free        (weighted RAIM)
//   threshold       T_D = chi2 quantile at 1 - P_FA
//   a bias b on row i makes T non-central chi2 with lambda = b^2 S_ii, S = I - G (G'G)^-1 G';
//   the smallest lambda detected with probability 1 - P_MD solves P(chi2_nc(dof, lambda) < T_D) = P_MD
//   slope_i = |A_pos,i| / sqrt(S_ii), A = (G'G)^-1 G'; PL = max_i slope_i sqrt(lambda)
// (Walter & Enge 1995, "Weighted RAIM for precision approach"; Brown 1992 for the slope idea).
// The threshold, the missed-detection non-centrality and the normal quantile are core's
// (imgiv/core/chi_square.h), shared with the integrity layer.
#include <Eigen/Core>

namespace imgiv::gnss {

struct RaimOptions {
  bool enabled = true;        // fault detection and exclusion
  double p_fa = 1e-3;         // false alarm probability of the chi2 test
  double p_md = 1e-3;         // missed detection probability for the protection level
  double p_hmi = 1e-7;        // integrity risk for the fault-free term of the protection level
  int max_exclusions = 8;     // at most this many satellites excluded an epoch
};

struct SlopeResult {
  Eigen::VectorXd slope_h;  // per row
  Eigen::VectorXd slope_v;
  Eigen::VectorXd s_diag;   // diagonal of S = I - G (G'G)^-1 G'
};

/// Slopes of a whitened design G whose first three columns are east, north, up.
SlopeResult computeSlopes(const Eigen::MatrixXd& G);

}  // namespace imgiv::gnss
