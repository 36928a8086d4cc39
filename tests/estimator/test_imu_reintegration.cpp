// The estimator's IMU re-integration (EstimatorOptions::reintegrate_imu): at each keyframe of a
// simulated GNSS/INS run, every IMU factor whose bias estimate before the solve was past the
// thresholds from its integration bias holds a pre-integration from scratch at that estimate,
// and every other one keeps its integration bias.
#include <map>

#include <gtest/gtest.h>

#include "imgiv/core/key.h"
#include "imgiv/estimator/estimator.h"
#include "imgiv/factors/imu_factor.h"
#include "dataset_feed.h"
#include "sim_dataset.h"

namespace imgiv::estimator {
namespace {

using factors::Vector6;

// The window's IMU factors by their B_i key.
std::map<Key, const factors::ImuFactor*> imuFactors(const FactorGraph& graph) {
  std::map<Key, const factors::ImuFactor*> by_bias;
  for (const auto& f : graph.slots())
    if (auto* imu = dynamic_cast<const factors::ImuFactor*>(f.get())) by_bias[imu->keys()[3]] = imu;
  return by_bias;
}

struct Counts {
  int moved = 0, kept = 0;
};

// At a keyframe: the factors before it (integration biases, and the bias estimates the
// re-integration saw) against the same factors after it.
void checkKeyframe(const std::map<Key, Vector6>& bias_hat_before, const std::map<Key, Vector6>& estimate_before,
                   const Estimator& est, const factors::ImuParams& params, Counts& counts) {
  const auto params_ptr = std::make_shared<const factors::ImuParams>(params);
  for (const auto& [b_i, factor] : imuFactors(est.graph())) {
    if (!bias_hat_before.count(b_i)) continue;  // new at this keyframe
    const Vector6& b_hat = bias_hat_before.at(b_i);
    const Vector6& b = estimate_before.at(b_i);
    const bool past = (b.head<3>() - b_hat.head<3>()).norm() > params.accel_bias_reintegration_threshold ||
                      (b.tail<3>() - b_hat.tail<3>()).norm() > params.gyro_bias_reintegration_threshold;
    const factors::ImuPreintegration& pim = factor->preintegration();
    if (!past) {
      EXPECT_EQ(pim.biasHat(), b_hat);
      ++counts.kept;
      continue;
    }
    ++counts.moved;
    EXPECT_EQ(pim.biasHat(), b);
    factors::ImuPreintegration expected(params_ptr, b);
    for (const auto& s : pim.samples()) expected.addSample(s);
    EXPECT_LT((pim.deltaAlpha() - expected.deltaAlpha()).norm(), 1e-9);
    EXPECT_LT((pim.deltaBeta() - expected.deltaBeta()).norm(), 1e-9);
    EXPECT_LT(Rot3::Log(pim.deltaRotation().inverse() * expected.deltaRotation()).norm(), 1e-12);
  }
}

TEST(ImuReintegration, FactorsPastTheThresholdAreIntegratedAgainAtTheEstimateAndTheOthersKept) {
  const std::string data = testing::simulatedDataset(40.0, false);
  EstimatorOptions eo;
  eo.gravity_magnitude = 9.78772785394422;
  eo.time_budget_s = 10.0;
  // Below VINS-Mono's thresholds, so that 40 s have factors on both sides of them.
  eo.imu.accel_bias_reintegration_threshold = 0.005;
  eo.imu.gyro_bias_reintegration_threshold = 2e-4;
  Estimator est(eo);
  Counts counts;
  testing::feedDataset(data, est, 0.004, [&](double t, const std::vector<factors::SatelliteMeasurement>& meas) {
    std::map<Key, Vector6> bias_hat, estimate;
    for (const auto& [b_i, factor] : imuFactors(est.graph())) {
      bias_hat[b_i] = factor->preintegration().biasHat();
      estimate[b_i] = est.values().at<Vector6>(b_i);
    }
    const int before = est.imuReintegrations();
    if (est.addGnss(t, meas)->keyframe)
      checkKeyframe(bias_hat, estimate, est, eo.imu, counts);
    else
      EXPECT_EQ(est.imuReintegrations(), before);  // only before a keyframe's solve
    return true;
  });
  EXPECT_GT(counts.moved, 10);
  EXPECT_GT(counts.kept, 10);
  EXPECT_GE(est.imuReintegrations(), counts.moved);  // and those that then left the window
}

}  // namespace
}  // namespace imgiv::estimator
