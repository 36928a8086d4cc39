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
  // A first guess from the normal approximation χ²(k, λ) ≈ N(k + λ, 2(k + 2λ)): with
  // z = Φ⁻¹(P_MD) and a = T − k, (a − λ)² = 2z²(k + 2λ), the root above a. Within a few per
  // cent for large k (1.7 % at k = 1473), so that the bracket below takes one or two
  // evaluations instead of doubling from T, and TOMS 748 a few within it (each non-central
  // CDF costs microseconds at k ~ 10³).
  const double z = boost::math::quantile(boost::math::normal(), p_md);
  const double a = threshold - dof, b = a + 2.0 * z * z;
  const double guess = b + std::sqrt(std::max(0.0, b * b - a * a + 2.0 * z * z * dof));
  double lo = 0.0, hi = 0.0, flo = f0, fhi = 0.0;
  const double first = std::isfinite(guess) && guess > 0.0 ? guess : std::max(1.0, threshold);
  const double f_first = f(first);
  double step = 1.05;
  if (f_first > 0.0) {  // the root lies above
    lo = first;
    flo = f_first;
    for (hi = lo * step, fhi = f(hi); fhi > 0.0; fhi = f(hi)) {
      lo = hi;
      flo = fhi;
      step *= step;
      hi = lo * step;
      if (hi > 1e12) throw std::runtime_error("missedDetectionNonCentrality: no bracket");
    }
  } else {  // at or below
    hi = first;
    fhi = f_first;
    for (lo = hi / step, flo = f(lo); flo <= 0.0 && lo > 1e-12; flo = f(lo)) {
      hi = lo;
      fhi = flo;
      step *= step;
      lo = hi / step;
    }
    if (flo <= 0.0) {  // f(λ) ≤ 0 down to 1e-12: the root is 0 within round-off
      lo = 0.0;
      flo = f0;
    }
  }
  if (fhi == 0.0) return hi;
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
