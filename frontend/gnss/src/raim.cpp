#include "imgiv/gnss/raim.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

namespace imgiv::gnss {

SlopeResult computeSlopes(const Eigen::MatrixXd& G) {
  const Eigen::MatrixXd P = (G.transpose() * G).inverse();
  const Eigen::MatrixXd A = P * G.transpose();
  const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(G.rows(), G.rows()) - G * A;
  SlopeResult r;
  const Eigen::Index n = G.rows();
  r.slope_h.resize(n);
  r.slope_v.resize(n);
  r.s_diag = S.diagonal();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = r.s_diag(i);
    if (s <= 1e-10) {
      // A row the model fits exactly: harmless when it does not move the position (the only
      // satellite of a clock), undetectable otherwise.
      const bool moves = std::hypot(A(0, i), A(1, i)) > 1e-9 || std::fabs(A(2, i)) > 1e-9;
      r.slope_h(i) = r.slope_v(i) = moves ? std::numeric_limits<double>::infinity() : 0.0;
      continue;
    }
    r.slope_h(i) = std::sqrt(A(0, i) * A(0, i) + A(1, i) * A(1, i)) / std::sqrt(s);
    r.slope_v(i) = std::fabs(A(2, i)) / std::sqrt(s);
  }
  return r;
}

}  // namespace imgiv::gnss
