#include "imgiv/core/chi_square.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/poisson.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <boost/math/tools/roots.hpp>

namespace imgiv {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Boost.Math in double throughout: its default promotes double arguments to long double, whose
// powl and expl cost more than the whole mixture sum; its double algorithms are accurate to a
// few ulps.
using InDouble = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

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

NonCentralChiSquareCdfAt::NonCentralChiSquareCdfAt(int dof, double threshold)
    : a0_(0.5 * dof), z_(0.5 * threshold) {
  if (dof <= 0) throw std::invalid_argument("NonCentralChiSquareCdfAt: dof must be > 0, got " + std::to_string(dof));
  if (!(threshold > 0.0) || !std::isfinite(threshold))
    throw std::invalid_argument("NonCentralChiSquareCdfAt: the threshold must be finite and > 0, got " +
                                std::to_string(threshold));
}

void NonCentralChiSquareCdfAt::extendTo(int j_max) {
  // Downward from the top: P(a − 1, z) = P(a, z) + d(a), d(a) = z^(a−1) e^(−z) / Γ(a) (Boost's
  // gamma_p_derivative), d(a − 1) = d(a) (a − 1) / z. The recursion starts, from Boost, at the
  // first a whose d(a) is above e^−640 (~1e-278), or that is at most z + 1: from a denormal start
  // its relative error would carry into every P below. Above that a (far in the upper tail),
  // P(a, z) < d(a) z / (a − z) is taken as 0. Below z, P is near 1 and tiny d do not matter.
  const int top = std::max(j_max, 2 * static_cast<int>(p_.size()));
  p_.assign(static_cast<std::size_t>(top) + 1, 0.0);
  const double log_z = std::log(z_);
  // Whether the recursion may start at j: true on [0, j*], false above (log d(a) falls with a
  // for a > z + ½), so the largest such j is found by bisection.
  auto usable = [&](int j) {
    const double a = a0_ + j;
    return a <= z_ + 1.0 || (a - 1.0) * log_z - z_ - boost::math::lgamma(a, InDouble()) >= -640.0;
  };
  int j = top;
  if (!usable(top)) {
    if (!usable(0)) return;  // every P(a0 + j, z) below ~1e-278 (a above z throughout)
    int lo = 0, hi = top;    // usable(lo), !usable(hi)
    while (hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      (usable(mid) ? lo : hi) = mid;
    }
    j = lo;
  }
  double a = a0_ + j;
  double p = boost::math::gamma_p(a, z_, InDouble());
  double d = boost::math::gamma_p_derivative(a, z_, InDouble());
  p_[static_cast<std::size_t>(j)] = p;
  for (int step = 1; j > 0; --j, ++step) {
    p += d;
    p_[static_cast<std::size_t>(j - 1)] = p;
    a -= 1.0;
    // Every 128 steps d from Boost again: the recursion's round-off grows with its length
    // (~1e-13 over 2000 steps), a restart keeps it at that of 128.
    d = step % 128 == 0 ? boost::math::gamma_p_derivative(a, z_, InDouble()) : d * a / z_;
  }
}

double NonCentralChiSquareCdfAt::operator()(double lambda) {
  if (!(lambda >= 0.0) || !std::isfinite(lambda))
    throw std::invalid_argument("NonCentralChiSquareCdfAt: λ must be finite and ≥ 0, got " + std::to_string(lambda));
  const double mu = 0.5 * lambda;
  // Past λ = 2·10⁶ the table would hold millions of gammas: Boost's CDF for that one λ.
  if (mu > 1e6) return boost::math::cdf(boost::math::non_central_chi_squared(2.0 * a0_, lambda), 2.0 * z_);
  // Σ_j w_j P_j with w_j = e^(−μ) μ^j / j!, from the mode outward (w_{j±1} by recurrence) until
  // a term is below 1e-17 of the sum (the P_j are at most 1 and fall with j).
  const int mode = static_cast<int>(std::floor(mu));
  // The upper end: the Poisson tail beyond μ + 10 √μ + 40 is far below 1e-17.
  const int upper = mode + static_cast<int>(10.0 * std::sqrt(mu)) + 40;
  if (static_cast<int>(p_.size()) <= upper) extendTo(upper);
  if (mu == 0.0) return p_[0];
  const double w_mode = boost::math::pdf(boost::math::poisson_distribution<double, InDouble>(mu), mode);
  double sum = w_mode * p_[static_cast<std::size_t>(mode)];
  double w = w_mode;
  for (int j = mode + 1; j <= upper; ++j) {
    w *= mu / j;
    const double term = w * p_[static_cast<std::size_t>(j)];
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  w = w_mode;
  for (int j = mode - 1; j >= 0; --j) {
    w *= (j + 1) / mu;
    sum += w * p_[static_cast<std::size_t>(j)];
    if (w < 1e-17 * sum) break;
  }
  return std::min(sum, 1.0);
}

double missedDetectionNonCentrality(double threshold, int dof, double p_md) {
  requireProbability(p_md, "missedDetectionNonCentrality: P_MD");
  if (dof <= 0 || !std::isfinite(threshold)) return kInf;
  if (!(threshold > 0.0)) return 0.0;
  // f(λ) = P(χ²(dof, λ) < T) − P_MD decreases in λ.
  NonCentralChiSquareCdfAt cdf(dof, threshold);
  auto f = [&](double lambda) { return cdf(std::max(lambda, 0.0)) - p_md; };
  const double f0 = f(0.0);
  if (f0 <= 0.0) return 0.0;
  // A first guess from the normal approximation χ²(k, λ) ≈ N(k + λ, 2(k + 2λ)): with
  // z = Φ⁻¹(P_MD) and a = T − k, (a − λ)² = 2z²(k + 2λ), the root above a. Within a few per
  // cent for large k (1.7 % at k = 1473), so that the bracket below takes one or two
  // evaluations instead of doubling from T, and TOMS 748 a few within it.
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

}  // namespace imgiv
