// Thresholds, λ_a and K_md against closed forms, χ² tables and Boost directly.
#include <cmath>
#include <limits>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <gtest/gtest.h>

#include "imgiv/core/chi_square.h"

using namespace imgiv;

TEST(ChiSquare, ChiSquareThresholdClosedForms) {
  // dof 1: T = (Φ⁻¹(1 − P_FA/2))²; tabulated 3.841458820694124 for 0.05.
  EXPECT_NEAR(chiSquareThreshold(0.05, 1), 3.841458820694124, 1e-12);
  // dof 2: the χ²(2) survival is exp(−T/2), so T = −2 ln P_FA.
  for (double p : {0.1, 1e-3, 1e-7}) EXPECT_NEAR(chiSquareThreshold(p, 2), -2.0 * std::log(p), 1e-9 * -std::log(p));
  // dof 4: survival exp(−T/2)(1 + T/2).
  const double t4 = chiSquareThreshold(1e-5, 4);
  EXPECT_NEAR(std::exp(-t4 / 2) * (1 + t4 / 2), 1e-5, 1e-15);
  EXPECT_TRUE(std::isinf(chiSquareThreshold(0.05, 0)));
}

TEST(ChiSquare, NonCentralityDof1ClosedForm) {
  // χ²(1, λ) = (z + √λ)²: P(< T) = Φ(√T − √λ) − Φ(−√T − √λ).
  const boost::math::normal n;
  for (double pfa : {0.05, 1e-3, 1e-5})
    for (double pmd : {0.1, 1e-2, 1e-3}) {
      const double T = chiSquareThreshold(pfa, 1);
      const double lambda = missedDetectionNonCentrality(pfa, pmd, 1);
      const double s = std::sqrt(lambda), r = std::sqrt(T);
      EXPECT_NEAR(boost::math::cdf(n, r - s) - boost::math::cdf(n, -r - s), pmd, 1e-9 * pmd) << pfa << " " << pmd;
    }
}

TEST(ChiSquare, NonCentralityAgainstBoostFindNonCentrality) {
  // Up to the block sizes of a sliding window (GNSS ~300 rows, vision ~1500), where the
  // bracket starts from the normal approximation.
  for (int dof : {1, 2, 5, 17, 60, 290, 1473})
    for (double pmd : {0.5, 0.2, 1e-3, 1e-7}) {
      const double T = chiSquareThreshold(1e-4, dof);
      const double ours = missedDetectionNonCentrality(T, dof, pmd);
      const double boost_l = boost::math::non_central_chi_squared::find_non_centrality(dof, T, pmd);
      EXPECT_NEAR(ours, boost_l, 1e-6 * boost_l) << dof;
      EXPECT_NEAR(boost::math::cdf(boost::math::non_central_chi_squared(dof, ours), T), pmd, 1e-8);
    }
  EXPECT_TRUE(std::isinf(missedDetectionNonCentrality(0.05, 0.01, 0)));
  // A P_MD above P(χ²(dof) < T) needs no bias at all.
  EXPECT_EQ(missedDetectionNonCentrality(0.05, 0.99, 3), 0.0);
}

// The mixture with its gammas kept, against Boost's CDF (one λ at a time, in long double) over
// the dof of the blocks and beyond, thresholds from the median to P_FA 1e-9, λ from 0 to 2·10⁴
// (the upper tail of the table, where the gammas underflow, included), and against the series
// summed in 40-digit arithmetic (mpmath) at the λ_a of the reference window's blocks.
TEST(ChiSquare, NonCentralCdfAtOneThresholdEqualsBoostAndTheSeries) {
  for (int dof : {1, 2, 3, 5, 17, 60, 290, 1473, 5000})
    for (double pfa : {0.5, 1e-2, 1e-5, 1e-9}) {
      const double T = chiSquareThreshold(pfa, dof);
      NonCentralChiSquareCdfAt cdf(dof, T);
      EXPECT_NEAR(cdf(0.0), boost::math::cdf(boost::math::chi_squared(dof), T),
                  1e-13 * boost::math::cdf(boost::math::chi_squared(dof), T));
      // Descending too: the table grows (rebuilt) on the way up and is reused on the way down.
      for (double lambda : {1e-3, 0.1, 1.0, 10.0, 64.0, 225.0, 449.0, 1000.0, 5000.0, 20000.0, 3.0, 300.0}) {
        const double boost_p = boost::math::cdf(boost::math::non_central_chi_squared(dof, lambda), T);
        if (boost_p < 1e-200) continue;
        EXPECT_NEAR(cdf(lambda), boost_p, 1e-12 * boost_p) << "dof " << dof << ", T " << T << ", λ " << lambda;
      }
    }
  const struct {
    int dof;
    double T, lambda, series;
  } exact[] = {{3, 25.9, 64.4, 0.00099541277587102951023},
               {290, 404.375, 226.0, 0.00099754360299926155544},
               {1473, 1716.04, 449.08, 0.0009998182538899488573},
               {1473, 1716.04, 1000.0, 2.4847191984470005994e-24}};
  for (const auto& e : exact) {
    NonCentralChiSquareCdfAt cdf(e.dof, e.T);
    EXPECT_NEAR(cdf(e.lambda), e.series, 1e-13 * e.series) << "dof " << e.dof;
  }
  NonCentralChiSquareCdfAt cdf(3, 10.0);
  EXPECT_THROW(cdf(-1.0), std::invalid_argument);
  EXPECT_THROW(cdf(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(NonCentralChiSquareCdfAt(0, 10.0), std::invalid_argument);
  EXPECT_THROW(NonCentralChiSquareCdfAt(3, 0.0), std::invalid_argument);
  EXPECT_THROW(NonCentralChiSquareCdfAt(3, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

TEST(ChiSquare, BilateralNormalQuantile) {
  EXPECT_NEAR(bilateralNormalQuantile(0.05), 1.959963984540054, 1e-12);
  EXPECT_NEAR(bilateralNormalQuantile(std::erfc(1.0 / std::sqrt(2.0))), 1.0, 1e-12);  // P(|z| > 1)
  EXPECT_NEAR(bilateralNormalQuantile(std::erfc(5.0 / std::sqrt(2.0))), 5.0, 1e-9);
  EXPECT_EQ(bilateralNormalQuantile(1.0), 0.0);
  EXPECT_EQ(bilateralNormalQuantile(2.0), 0.0);
  EXPECT_TRUE(std::isinf(bilateralNormalQuantile(0.0)));
}

TEST(ChiSquare, ThresholdsMatchTables) {
  // Standard chi-square tables at alpha = 0.001 (also RTKLIB's chisqr[] table).
  EXPECT_NEAR(chiSquareThreshold(1e-3, 1), 10.828, 1e-3);
  EXPECT_NEAR(chiSquareThreshold(1e-3, 5), 20.515, 1e-3);
  EXPECT_NEAR(chiSquareThreshold(1e-3, 10), 29.588, 1e-3);
  EXPECT_NEAR(bilateralNormalQuantile(0.05), 1.959964, 1e-6);
}
