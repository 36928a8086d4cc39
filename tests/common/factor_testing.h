#pragma once
// The shared Jacobian check of every factor, as GTSAM's EXPECT_CORRECT_FACTOR_JACOBIANS:
// the analytic Jacobians of evaluateError against central differences along each tangent
// direction of each key (retract ±h), so manifold variables are checked on their manifold.
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "imgiv/core/factor.h"
#include "imgiv/core/values.h"

namespace imgiv::testing {

/// A vector of three values drawn uniformly from [-scale, scale].
inline Eigen::Vector3d randVec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  return scale * Eigen::Vector3d(U(rng), U(rng), U(rng));
}

/// Central-difference Jacobians of factor.evaluateError at values, one block per key.
inline std::vector<Eigen::MatrixXd> numericalJacobians(const Factor& factor, const Values& values,
                                                       double step = 1e-6) {
  std::vector<Eigen::MatrixXd> H;
  Eigen::VectorXd e_plus(factor.dim()), e_minus(factor.dim());
  for (Key key : factor.keys()) {
    const int n = values.dim(key);
    Eigen::MatrixXd Hk(factor.dim(), n);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
      Values plus = values, minus = values;
      delta[j] = step;
      plus.retractInPlace(key, delta.data());
      delta[j] = -step;
      minus.retractInPlace(key, delta.data());
      factor.evaluateError(plus, e_plus, nullptr);
      factor.evaluateError(minus, e_minus, nullptr);
      Hk.col(j) = (e_plus - e_minus) / (2.0 * step);
    }
    H.push_back(Hk);
  }
  return H;
}

/// Checks every analytic Jacobian block against central differences:
/// max |H − H_num| ≤ tolerance · max(1, max |H_num|) per block.
inline ::testing::AssertionResult factorJacobiansCorrect(const Factor& factor, const Values& values,
                                                         double tolerance = 1e-6,
                                                         double step = 1e-6) {
  std::vector<Eigen::MatrixXd> H;
  for (Key key : factor.keys()) H.emplace_back(factor.dim(), values.dim(key));
  Eigen::VectorXd e(factor.dim());
  if (!factor.evaluateError(values, e, &H))
    return ::testing::AssertionFailure() << "evaluateError returned false at the test point";
  if (!e.allFinite()) return ::testing::AssertionFailure() << "error is not finite: " << e.transpose();
  const std::vector<Eigen::MatrixXd> H_num = numericalJacobians(factor, values, step);
  for (std::size_t i = 0; i < H.size(); ++i) {
    const double scale = std::max(1.0, H_num[i].cwiseAbs().maxCoeff());
    const double diff = (H[i] - H_num[i]).cwiseAbs().maxCoeff();
    if (!(diff <= tolerance * scale)) {
      std::ostringstream os;
      os << "Jacobian wrt key " << keyToString(factor.keys()[i]) << " (block " << i
         << ") differs by " << diff << " (scale " << scale << ")\nanalytic:\n"
         << H[i] << "\nnumerical:\n"
         << H_num[i];
      return ::testing::AssertionFailure() << os.str();
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace imgiv::testing

#define EXPECT_CORRECT_FACTOR_JACOBIANS(factor, values, tolerance) \
  EXPECT_TRUE(::imgiv::testing::factorJacobiansCorrect((factor), (values), (tolerance)))
