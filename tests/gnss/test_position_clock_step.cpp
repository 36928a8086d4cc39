// The snapshot Gauss-Newton step (position_clock_step.h) against the weighted normal equations
// formed densely here, with two clock columns and redundant rows, and one Gauss-Newton
// iteration sequence against a receiver position and clocks it must recover from exact ranges.
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <imgiv/gnss/position_clock_step.h>

namespace imgiv::gnss {
namespace {

TEST(PositionClockStep, SolvesTheWeightedNormalEquations) {
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<LinearizedPseudorange> rows;
  for (int i = 0; i < 9; ++i) {
    LinearizedPseudorange r;
    r.los = Eigen::Vector3d(N(rng), N(rng), std::abs(N(rng)) + 0.2).normalized();
    r.clock_column = i < 5 ? 3 : 4;
    r.weight = 1.0 / (0.5 + std::abs(N(rng)));
    r.whitened_residual = 3.0 * N(rng);
    rows.push_back(r);
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(9, 5);  // unwhitened Jacobian of z − h(x)
  Eigen::VectorXd z(9), w(9);
  for (int i = 0; i < 9; ++i) {
    A.block<1, 3>(i, 0) = -rows[i].los.transpose();
    A(i, rows[i].clock_column) = 1.0;
    w(i) = rows[i].weight;
    z(i) = rows[i].whitened_residual / rows[i].weight;
  }
  const Eigen::MatrixXd W = w.cwiseAbs2().asDiagonal();
  const Eigen::VectorXd expected = (A.transpose() * W * A).ldlt().solve(A.transpose() * W * z);
  Eigen::MatrixXd H;
  const Eigen::VectorXd dx = positionClockStep(rows, 5, &H);
  EXPECT_LT((dx - expected).norm(), 1e-10 * expected.norm());
  EXPECT_LT((H - w.asDiagonal() * A).norm(), 1e-15);
}

TEST(PositionClockStep, IteratesToTheReceiverFromTheCentreOfTheEarth) {
  const Eigen::Vector3d rx(-2.2e6, 5.0e6, 3.2e6);
  const double clock_m = 1234.5;
  std::vector<Eigen::Vector3d> sats = {{1.5e7, 2.0e7, 0.5e7}, {-1.2e7, 2.2e7, 0.9e7}, {-2.0e7, 0.8e7, 1.6e7},
                                       {0.2e7, 1.8e7, 1.9e7}, {-0.8e7, 1.1e7, 2.3e7}, {-1.9e7, 1.7e7, -0.4e7}};
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  for (int iter = 0; iter < 10; ++iter) {
    std::vector<LinearizedPseudorange> rows;
    for (const auto& s : sats) {
      const double z = (s - rx).norm() + clock_m;
      const Eigen::Vector3d d = s - x.head<3>();
      rows.push_back({d / d.norm(), 3, 0.5, 0.5 * (z - d.norm() - x(3))});
    }
    x += positionClockStep(rows, 4);
  }
  EXPECT_LT((x.head<3>() - rx).norm(), 1e-6);
  EXPECT_NEAR(x(3), clock_m, 1e-6);
}

}  // namespace
}  // namespace imgiv::gnss
