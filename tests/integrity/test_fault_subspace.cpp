// The worst fault of a subspace (fault_subspace.h) against dense algebra on the toy window and a
// brute-force search over random directions of the subspace: the reported slope is at least every
// sampled ratio |(K u)_q| / √d_u, and its argmax attains it.
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/integrity/fault_subspace.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

namespace {

struct Dense {
  Eigen::MatrixXd U, KU, D;
};

Dense denseOf(const imgiv::integrity::testing::ToyWindow& w, const std::vector<FaultDirection>& basis, const std::vector<int>& test_rows) {
  Dense d;
  const Eigen::Index m = w.A.rows();
  d.U = Eigen::MatrixXd::Zero(m, static_cast<Eigen::Index>(basis.size()));
  for (std::size_t j = 0; j < basis.size(); ++j)
    for (std::size_t i = 0; i < basis[j].rows.size(); ++i)
      d.U(basis[j].rows[i], static_cast<Eigen::Index>(j)) += basis[j].values[static_cast<Eigen::Index>(i)];
  d.KU = w.G * w.Hinv * w.A.transpose() * d.U;
  const Eigen::MatrixXd SU = w.S * d.U;
  Eigen::MatrixXd SUt(static_cast<Eigen::Index>(test_rows.size()), d.U.cols());
  for (std::size_t i = 0; i < test_rows.size(); ++i) SUt.row(static_cast<Eigen::Index>(i)) = SU.row(test_rows[i]);
  d.D = SUt.transpose() * SUt;
  return d;
}

// Random whitened directions on rows (several shapes), and one that is the sum of the first two.
std::vector<FaultDirection> randomBasis(const std::vector<int>& rows, int p, std::mt19937& rng, bool dependent) {
  std::normal_distribution<double> n01;
  std::vector<FaultDirection> basis(static_cast<std::size_t>(p));
  for (auto& f : basis) {
    f.rows = rows;
    f.values = Eigen::VectorXd::NullaryExpr(static_cast<Eigen::Index>(rows.size()), [&] { return n01(rng); });
  }
  if (dependent) basis.push_back(sumOfFaults(basis[0], basis[1]));
  return basis;
}

}  // namespace

TEST(FaultSubspace, WorstDirectionBoundsEverySampledDirection) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 23);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  const std::vector<int> gnss = fa.rowsOf(SensorBlock::kGnss);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  for (const bool dependent : {false, true}) {
    // A 4-dimensional subspace on the IMU rows, tested by the IMU block and by the GNSS block.
    const std::vector<FaultDirection> basis = randomBasis(imu, 4, rng, dependent);
    for (const std::vector<int>* test : {&imu, &gnss}) {
      const SubspaceSlope s = subspaceSlope(fa, basis, *test);
      const Dense d = denseOf(*w, basis, *test);
      EXPECT_LT((s.noncentrality - d.D).norm(), 1e-8 * (1 + d.D.norm()));
      EXPECT_LT((s.effects - d.KU).norm(), 1e-9 * (1 + d.KU.norm()));
      for (int q = 0; q < 3; ++q) {
        ASSERT_TRUE(std::isfinite(s.slope[q]));
        auto ratio = [&](const Eigen::VectorXd& c) {
          const double e = d.KU.row(q).dot(c);
          return std::abs(e) / std::sqrt(c.dot(d.D * c));
        };
        double sampled = 0;
        for (int t = 0; t < 20000; ++t) {
          const Eigen::VectorXd c = Eigen::VectorXd::NullaryExpr(d.U.cols(), [&] { return n01(rng); });
          sampled = std::max(sampled, ratio(c));
        }
        // Every basis direction alone too.
        for (Eigen::Index j = 0; j < d.U.cols(); ++j) sampled = std::max(sampled, ratio(Eigen::VectorXd::Unit(d.U.cols(), j)));
        EXPECT_GE(s.slope[q], sampled * (1 - 1e-9)) << "axis " << q;
        // Attained by its argmax, and the search comes close (4 dimensions, 20000 samples).
        EXPECT_NEAR(ratio(s.argmax[static_cast<std::size_t>(q)]), s.slope[q], 1e-7 * s.slope[q]) << "axis " << q;
        EXPECT_GT(sampled, 0.9 * s.slope[q]) << "axis " << q;
      }
    }
  }
}

TEST(FaultSubspace, UndetectableDirectionThatMovesThePositionIsInfinite) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 29);
  FusedAnalysis fa(*w->marginals, w->G);
  std::mt19937 rng(9);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  const std::vector<FaultDirection> basis = randomBasis(imu, 2, rng, false);
  // Tested by no row: d = 0 for every direction that moves the position.
  const SubspaceSlope s = subspaceSlope(fa, basis, {});
  for (int q = 0; q < 3; ++q) EXPECT_TRUE(std::isinf(s.slope[q]));
  // The empty subspace moves nothing.
  const SubspaceSlope none = subspaceSlope(fa, {}, imu);
  EXPECT_EQ(none.slope, Eigen::Vector3d::Zero());
}

// In the monitor: a block whose faults are a subspace gets a max slope at least that of any fixed
// directions inside it (the basis, their sum), the way the IMU steps were taken one by one.
TEST(FaultSubspace, MonitorTakesTheWorstDirectionOfTheSubspace) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  std::mt19937 rng(3);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  const std::vector<FaultDirection> basis = randomBasis(imu, 3, rng, false);
  std::vector<FaultDirection> fixed = basis;
  fixed.push_back(combineFaults(basis, Eigen::Vector3d::Ones()));
  RiskConfig rc;
  rc.num_satellites = 6;
  const RiskAllocation alloc = allocateRisk(rc);
  std::vector<BlockSpec> specs;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision})
    specs.push_back({b, fa.rowsOf(b), {}, {}, 1e-5, 1.0});
  specs[1].single_row_faults = false;
  specs[1].extra_faults = fixed;
  const EpochIntegrity by_direction = evaluateFused(fa, specs, alloc, 6.0);
  specs[1].extra_faults.clear();
  specs[1].fault_subspaces = {basis};
  const EpochIntegrity by_subspace = evaluateFused(fa, specs, alloc, 6.0);
  const Dense d = denseOf(*w, basis, imu);
  for (int q = 0; q < 3; ++q) {
    EXPECT_GE(by_subspace.terms[1].max_slope[q], by_direction.terms[1].max_slope[q] * (1 - 1e-9)) << q;
    // Dense: √(k_qᵀ D⁻¹ k_q).
    const Eigen::VectorXd k = d.KU.row(q).transpose();
    EXPECT_NEAR(by_subspace.terms[1].max_slope[q], std::sqrt(k.dot(d.D.ldlt().solve(k))), 1e-7 * by_subspace.terms[1].max_slope[q]);
  }
  EXPECT_GE(by_subspace.levels.hpeb, by_direction.levels.hpeb * (1 - 1e-12));
}
