#include "imgiv/integrity/statistics.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/tools/roots.hpp>

namespace imgiv::integrity {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void requireProbability(double p, const char* what) {
  if (!(p > 0.0 && p < 1.0))
    throw std::invalid_argument(std::string(what) + " must be in (0, 1), got " + std::to_string(p));
}
}  // namespace

double chiSquareThreshold(double p_fa, int dof) {
  requireProbability(p_fa, "chiSquareThreshold: P_FA");
  if (dof <= 0) return kInf;
  const boost::math::chi_squared chi2(dof);
  return boost::math::quantile(boost::math::complement(chi2, p_fa));
}

double missedDetectionNonCentrality(double threshold, int dof, double p_md) {
  requireProbability(p_md, "missedDetectionNonCentrality: P_MD");
  if (dof <= 0 || !std::isfinite(threshold)) return kInf;
  if (!(threshold > 0.0)) return 0.0;
  // f(λ) = P(χ²(dof, λ) < T) − P_MD decreases in λ.
  auto f = [&](double lambda) {
    if (lambda <= 0.0) return boost::math::cdf(boost::math::chi_squared(dof), threshold) - p_md;
    return boost::math::cdf(boost::math::non_central_chi_squared(dof, lambda), threshold) - p_md;
  };
  const double f0 = f(0.0);
  if (f0 <= 0.0) return 0.0;
  double lo = 0.0, hi = std::max(1.0, threshold);
  double fhi = f(hi);
  while (fhi > 0.0) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e12) throw std::runtime_error("missedDetectionNonCentrality: no bracket");
    fhi = f(hi);
  }
  const double flo = (lo == 0.0) ? f0 : f(lo);
  std::uintmax_t iterations = 200;
  const auto r = boost::math::tools::toms748_solve(f, lo, hi, flo, fhi,
                                                   boost::math::tools::eps_tolerance<double>(48), iterations);
  return 0.5 * (r.first + r.second);
}

double missedDetectionNonCentrality(double p_fa, double p_md, int dof) {
  return missedDetectionNonCentrality(chiSquareThreshold(p_fa, dof), dof, p_md);
}

double bilateralNormalQuantile(double p) {
  if (std::isnan(p)) throw std::invalid_argument("bilateralNormalQuantile: NaN probability");
  if (p >= 1.0) return 0.0;
  if (p <= 0.0) return kInf;
  return boost::math::quantile(boost::math::complement(boost::math::normal(), 0.5 * p));
}

double perEpochFromPerHour(double p_hour, double epochs_per_hour) {
  if (!(p_hour >= 0.0 && p_hour < 1.0))
    throw std::invalid_argument("perEpochFromPerHour: probability must be in [0, 1)");
  if (!(epochs_per_hour >= 1.0))
    throw std::invalid_argument("perEpochFromPerHour: epochs_per_hour must be ≥ 1");
  return -std::expm1(std::log1p(-p_hour) / epochs_per_hour);
}

}  // namespace imgiv::integrity
