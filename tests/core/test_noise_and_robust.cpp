// Noise models and robust losses against closed forms.
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "imgiv/core/noise_model.h"
#include "imgiv/core/robust_loss.h"

using namespace imgiv;

TEST(NoiseModel, FullCovarianceWhitensToIdentityCovariance) {
  Eigen::Matrix3d M;
  M << 2.0, 0.3, -0.1, 0.3, 1.0, 0.2, -0.1, 0.2, 0.5;
  const auto noise = NoiseModel::Gaussian(M);
  // W A with W = L⁻¹ satisfies (W)ᵀ W = Σ⁻¹: whitening the identity gives W.
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(3, 3);
  noise->whitenRowsInPlace(W);
  EXPECT_LT((W.transpose() * W - M.inverse()).norm(), 1e-12);
  Eigen::VectorXd e = Eigen::Vector3d(1.0, -2.0, 0.5);
  const double mahalanobis = e.dot(M.inverse() * e);
  noise->whitenInPlace(e);
  EXPECT_NEAR(e.squaredNorm(), mahalanobis, 1e-12);
  EXPECT_NEAR(noise->sigmas()[0], std::sqrt(2.0), 1e-15);
  EXPECT_LT((noise->covariance() - M).norm(), 1e-12);
}

TEST(NoiseModel, DiagonalAndIsotropic) {
  const auto d = NoiseModel::Diagonal(Eigen::Vector2d(2.0, 0.5));
  Eigen::VectorXd e = Eigen::Vector2d(4.0, 1.0);
  d->whitenInPlace(e);
  EXPECT_DOUBLE_EQ(e[0], 2.0);
  EXPECT_DOUBLE_EQ(e[1], 2.0);
  EXPECT_EQ(NoiseModel::Isotropic(4, 3.0)->dim(), 4);
  EXPECT_DOUBLE_EQ(NoiseModel::Isotropic(4, 3.0)->sigmas()[3], 3.0);
  // Rows of a block, in a column-major matrix with an outer stride (a block of a larger one).
  Eigen::MatrixXd big = Eigen::MatrixXd::Constant(4, 3, 8.0);
  d->whitenRowsInPlace(big.block(1, 0, 2, 3));
  EXPECT_DOUBLE_EQ(big(1, 2), 4.0);
  EXPECT_DOUBLE_EQ(big(2, 2), 16.0);
  EXPECT_DOUBLE_EQ(big(0, 2), 8.0);
  EXPECT_DOUBLE_EQ(big(3, 2), 8.0);
  // A size that is not the noise's dimension is refused.
  Eigen::VectorXd wrong = Eigen::Vector3d::Ones();
  EXPECT_THROW(d->whitenInPlace(wrong), std::invalid_argument);
  Eigen::MatrixXd wrong_rows = Eigen::MatrixXd::Ones(3, 2);
  EXPECT_THROW(d->whitenRowsInPlace(wrong_rows), std::invalid_argument);
}

TEST(NoiseModel, JacobianBlocksWhitenedInOnePassAsRowByRowAndNonFiniteRefused) {
  // The one-pass whitening of a factor's blocks (Factor::linearize) against Σ^{-1/2} H written
  // out: diag(1/σ) H for diagonal and isotropic noise, L⁻¹ H by a dense solve for a full one;
  // and a block holding an ∞ or a NaN is refused.
  Eigen::Matrix3d cov;
  cov << 4.0, 1.0, 0.5, 1.0, 2.0, 0.3, 0.5, 0.3, 1.0;
  const Eigen::Matrix3d L = cov.llt().matrixL();
  const Eigen::Vector3d sig(2.0, 0.5, 3.0);
  const std::vector<std::pair<NoiseModel::shared_ptr, Eigen::Matrix3d>> models{
      {NoiseModel::Diagonal(sig), sig.cwiseInverse().asDiagonal()},
      {NoiseModel::Isotropic(3, 0.7), Eigen::Matrix3d::Identity() / 0.7},
      {NoiseModel::Gaussian(cov), L.inverse()}};
  for (const auto& [noise, whitener] : models) {
    std::vector<Eigen::MatrixXd> blocks{Eigen::MatrixXd::Random(3, 1), Eigen::MatrixXd::Random(3, 4),
                                        Eigen::MatrixXd::Random(3, 6)};
    const std::vector<Eigen::MatrixXd> original = blocks;
    ASSERT_TRUE(noise->whitenRowsOfFiniteBlocksInPlace(blocks));
    for (std::size_t a = 0; a < blocks.size(); ++a)
      EXPECT_LT((blocks[a] - whitener * original[a]).cwiseAbs().maxCoeff(), 1e-14);
    for (double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), std::nan("")}) {
      std::vector<Eigen::MatrixXd> with_bad = original;
      with_bad[1](2, 3) = bad;
      EXPECT_FALSE(noise->whitenRowsOfFiniteBlocksInPlace(with_bad));
    }
    std::vector<Eigen::MatrixXd> huge{Eigen::MatrixXd::Constant(3, 2, std::numeric_limits<double>::max())};
    EXPECT_TRUE(noise->whitenRowsOfFiniteBlocksInPlace(huge));  // finite before whitening: accepted
  }
  std::vector<Eigen::MatrixXd> wrong{Eigen::MatrixXd::Ones(2, 2)};
  EXPECT_THROW(NoiseModel::Isotropic(3, 1.0)->whitenRowsOfFiniteBlocksInPlace(wrong), std::invalid_argument);
}

TEST(NoiseModel, RejectsInvalidInput) {
  EXPECT_THROW(NoiseModel::Isotropic(2, 0.0), std::invalid_argument);
  EXPECT_THROW(NoiseModel::Isotropic(2, std::nan("")), std::invalid_argument);
  EXPECT_THROW(NoiseModel::Diagonal(Eigen::Vector2d(1.0, -1.0)), std::invalid_argument);
  Eigen::Matrix2d not_pd;
  not_pd << 1.0, 2.0, 2.0, 1.0;
  EXPECT_THROW(NoiseModel::Gaussian(not_pd), std::invalid_argument);
  Eigen::Matrix2d asym;
  asym << 1.0, 0.5, 0.0, 1.0;
  EXPECT_THROW(NoiseModel::Gaussian(asym), std::invalid_argument);
}

TEST(RobustLoss, WeightIsTheDerivativeOfRho) {
  const HuberLoss huber(1.345);
  const CauchyLoss cauchy(2.0);
  for (double s : {0.01, 0.5, 1.0, 1.8, 4.0, 25.0, 400.0}) {
    const double h = 1e-6 * s;
    EXPECT_NEAR(huber.weight(s), (huber.rho(s + h) - huber.rho(s - h)) / (2 * h), 1e-6);
    EXPECT_NEAR(cauchy.weight(s), (cauchy.rho(s + h) - cauchy.rho(s - h)) / (2 * h), 1e-6);
  }
  EXPECT_DOUBLE_EQ(huber.rho(1.0), 1.0);             // quadratic inside
  EXPECT_DOUBLE_EQ(huber.rho(9.0), 2 * 1.345 * 3.0 - 1.345 * 1.345);
  EXPECT_DOUBLE_EQ(cauchy.rho(4.0), 4.0 * std::log(2.0));
}
