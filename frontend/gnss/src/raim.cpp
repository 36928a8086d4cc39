#include "imgiv/gnss/raim.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>

namespace imgiv::gnss {

double chiSquareThreshold(int dof, double p_fa) {
  if (dof < 1) throw std::invalid_argument("chiSquareThreshold: dof must be >= 1");
  boost::math::chi_squared dist(dof);
  return boost::math::quantile(boost::math::complement(dist, p_fa));
}

double missedDetectionNoncentrality(int dof, double threshold, double p_md) {
  if (dof < 1) throw std::invalid_argument("missedDetectionNoncentrality: dof must be >= 1");
  // P(chi2_nc < T) decreases monotonically in lambda: bisection.
  auto miss = [&](double lambda) {
    if (lambda <= 0.0) return boost::math::cdf(boost::math::chi_squared(dof), threshold);
    return boost::math::cdf(boost::math::non_central_chi_squared(dof, lambda), threshold);
  };
  double lo = 0.0, hi = 10.0;
  while (miss(hi) > p_md && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 100 && hi - lo > 1e-9 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (miss(mid) > p_md ? lo : hi) = mid;
  }
  return hi;
}

double normalTwoSidedQuantile(double p) {
  return boost::math::quantile(boost::math::complement(boost::math::normal(0.0, 1.0), p / 2.0));
}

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
