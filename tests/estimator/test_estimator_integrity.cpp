// The estimator's integrity step end to end on a fault-free 60 s sports field with camera
// (seed 1), and the exclusion wrapper against its definition.
//  * false alarms: the expected count is Σ over evaluated epochs of 1 − (1 − P_FA)^(tested
//    blocks) ≈ 3·1e-5 per epoch, ~0.003 over the run, so any false alarm is a failure
//    (probability < 1 % if the tests are calibrated);
//  * no misleading epoch (HPE > HPEB) and a finite average HPEB above the average HPE;
//  * every GNSS epoch appears in epochs.csv (the estimator answers each one).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "imgiv/estimator/dataset_runner.h"
#include "imgiv/estimator/excluded_factor.h"
#include "imgiv/factors/prior_factor.h"
#include "sim_dataset.h"

namespace imgiv::estimator {
namespace {

TEST(EstimatorIntegrity, FaultFreeRunHasNoFalseAlarmAndBoundsTheError) {
  const std::string data = testing::simulatedDataset(60.0, true);
  RunOptions ro;
  ro.dataset = data;
  ro.out_dir = (std::filesystem::path(data) / "run_integrity").string();
  ro.estimator.integrity.enabled = true;
  const RunSummary s = runDataset(ro);
  std::cout << toJson(s);
  ASSERT_TRUE(s.has_truth);
  EXPECT_EQ(s.output_epochs, s.gnss_epochs);
  EXPECT_GT(s.integrity.evaluated_epochs, 80);
  EXPECT_EQ(s.integrity.evaluated_epochs, s.integrity.fault_free_epochs);
  EXPECT_LT(s.integrity.expected_false_alarms, 0.01);
  EXPECT_EQ(s.integrity.false_alarms, 0);
  EXPECT_EQ(s.integrity.misleading, 0);
  EXPECT_EQ(s.integrity.hazardous, 0);
  EXPECT_GT(s.integrity.hpeb_mean, s.integrity.hpe_mean);
  EXPECT_TRUE(std::isfinite(s.integrity.hpeb_mean));
  // epochs.csv: one row per GNSS epoch.
  std::ifstream in(std::filesystem::path(ro.out_dir) / "epochs.csv");
  std::string line;
  int rows = -1;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, s.gnss_epochs);
}

TEST(ExcludedFactor, SameResidualWithScaledInformationOutsideEveryBlock) {
  using namespace imgiv::symbol_shorthand;
  Values v;
  v.insert(P(0), Eigen::Vector3d(1.0, -2.0, 0.5));
  auto prior = std::make_shared<factors::PriorFactor<Eigen::Vector3d>>(
      P(0), Eigen::Vector3d(0.2, 0.1, -0.3), NoiseModel::Diagonal(Eigen::Vector3d(0.5, 1.0, 2.0)), 7);
  const ExcludedFactor ex(prior, 100.0);
  EXPECT_EQ(ex.block(), SensorBlock::kOther);
  EXPECT_EQ(ex.originalBlock(), prior->block());
  EXPECT_EQ(ex.blockId(), 7);
  LinearizedFactor a, b;
  ASSERT_TRUE(prior->linearize(v, a));
  ASSERT_TRUE(ex.linearize(v, b));
  // Whitened Jacobian and error are 1/scale of the original's: information / scale².
  EXPECT_LT((b.A[0] * 100.0 - a.A[0]).norm(), 1e-12);
  EXPECT_LT((b.b * 100.0 - a.b).norm(), 1e-12);
}

}  // namespace
}  // namespace imgiv::estimator
