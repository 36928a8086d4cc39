// The range-beacon example's own factors: analytic Jacobians against central differences,
// the errors against their closed forms, and the process covariance against a Monte Carlo of
// the continuous white-noise acceleration it discretizes.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "factor_testing.h"
#include "range_beacon_factors.h"

using namespace imgiv;
using namespace imgiv::examples;
using symbol_shorthand::X;

TEST(RangeBeaconFactors, JacobiansMatchCentralDifferences) {
  Values values;
  values.insert(X(0), PlanarState(3.0, -4.0, 1.5, 0.3));
  values.insert(X(1), PlanarState(3.8, -3.7, 1.4, 0.5));
  const ConstantVelocityFactor motion(X(0), X(1), 0.5, 0.05);
  EXPECT_CORRECT_FACTOR_JACOBIANS(motion, values, 1e-7);
  const RangeFactor range(X(1), Eigen::Vector2d(10.0, 20.0), 25.0, 0.5, 2);
  EXPECT_CORRECT_FACTOR_JACOBIANS(range, values, 1e-7);
  const StatePriorFactor prior(X(0), PlanarState(3.1, -4.2, 1.0, 0.0), Eigen::Matrix4d::Identity());
  EXPECT_CORRECT_FACTOR_JACOBIANS(prior, values, 1e-7);
}

TEST(RangeBeaconFactors, ErrorsAreTheirClosedForms) {
  Values values;
  values.insert(X(0), PlanarState(3.0, 4.0, 2.0, -1.0));
  values.insert(X(1), PlanarState(4.0, 3.5, 2.0, -1.0));
  Eigen::VectorXd e(1);
  ASSERT_TRUE(RangeFactor(X(0), Eigen::Vector2d::Zero(), 4.0, 1.0, 0).evaluateError(values, e, nullptr));
  EXPECT_DOUBLE_EQ(e[0], 1.0);  // |(3, 4)| − 4
  Eigen::VectorXd e4(4);
  ASSERT_TRUE(ConstantVelocityFactor(X(0), X(1), 0.5, 1.0).evaluateError(values, e4, nullptr));
  EXPECT_LT(e4.norm(), 1e-15);  // x1 = F x0 exactly
  // At the beacon the range has no direction: undefined.
  values.insert(X(2), PlanarState(1.0, 1.0, 0.0, 0.0));
  EXPECT_FALSE(RangeFactor(X(2), Eigen::Vector2d(1.0, 1.0), 0.0, 1.0, 0).evaluateError(values, e, nullptr));
}

TEST(RangeBeaconFactors, ProcessCovarianceIsThatOfIntegratedWhiteAcceleration) {
  // One axis over dt, the white acceleration of density q integrated in fine steps: the
  // sample covariance of (Δp − v0 dt, Δv) approaches q [dt³/3 dt²/2; dt²/2 dt].
  const double dt = 0.5, q = 0.2;
  const int substeps = 200, samples = 20000;
  const double h = dt / substeps;
  std::mt19937 rng(4);
  std::normal_distribution<double> normal;
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (int s = 0; s < samples; ++s) {
    double p = 0.0, v = 0.0;
    for (int i = 0; i < substeps; ++i) {
      const double a = normal(rng) * std::sqrt(q / h);
      p += v * h + 0.5 * a * h * h;
      v += a * h;
    }
    const Eigen::Vector2d x(p, v);
    S += x * x.transpose() / samples;
  }
  const Eigen::Matrix4d Q = ConstantVelocityModel::processCovariance(dt, q);
  const Eigen::Matrix2d axis{{Q(0, 0), Q(0, 2)}, {Q(2, 0), Q(2, 2)}};
  // Each entry within 4 standard errors of the sample covariance (≈ √(2/N) relative).
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(S(i, j), axis(i, j), 4.0 * std::sqrt(2.0 / samples) * std::sqrt(axis(i, i) * axis(j, j)));
  EXPECT_EQ(Q(0, 1), 0.0);  // the axes are independent
}
