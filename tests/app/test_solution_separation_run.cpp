// Solution separation in the estimator (IntegrityOptions::solution_separation) on a short
// simulated sports field with camera, through the dataset runner:
//  * every evaluated keyframe has a separation level: 4 sub-solutions per satellite of the
//    window (G, GI, GV, GIV) and one each for I, V and IV, no alarm on fault-free data, and no
//    error above HPL_ss;
//  * HPL_ss is at least its fault-free term alone: PL_q ≥ σ_q Q⁻¹(P_HMI,H / 4) on E and N, so
//    HPL_ss ≥ Q⁻¹(P_HMI,H / 4) √(σ_E² + σ_N²), with P_HMI,H the allocation's horizontal total
//    (from allocateRisk here);
//  * with a satellite prior that makes the pairs monitored, every pair of the window's
//    satellites is a mode of its own, every keyframe has a finite level, and none is below the
//    error.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/integrity/risk_allocation.h"
#include "../estimator/sim_dataset.h"

namespace imgiv::app {
namespace {

RunOptions separationRun(const std::string& data, const std::string& name) {
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.dataset = data;
  ro.out_dir = (std::filesystem::path(data) / name).string();
  ro.estimator.integrity.enabled = true;
  ro.estimator.integrity.solution_separation = true;
  return ro;
}

TEST(SolutionSeparationRun, EveryKeyframeHasALevelThatBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(25.0, true);
  RunOptions ro = separationRun(data, "run_ss");
  int keyframes = 0, levels = 0, below_floor = 0, misleading = 0;
  const estimator::IntegrityOptions& io = ro.estimator.integrity;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!r.keyframe || !r.integrity.evaluated) return;
    ++keyframes;
    const estimator::IntegrityReport& ir = r.integrity;
    if (!ir.separation_evaluated) return;
    ++levels;
    EXPECT_EQ((ir.separation_modes - 3) % 4, 0) << ir.separation_modes;
    EXPECT_GE(ir.separation_modes, 4 * 6 + 3);
    EXPECT_FALSE(ir.alarm_ss);
    // The fault-free term alone, at the allocation of this epoch's N_sat.
    integrity::RiskConfig rc = io.perEpochRisk();
    rc.num_satellites = ir.num_satellites;
    double p_hmi_h = 0.0;
    for (const auto& m : integrity::allocateRisk(rc).allocated()) p_hmi_h += m.p_hmi_h;
    const double k = boost::math::quantile(boost::math::complement(boost::math::normal(), p_hmi_h / 4.0));
    const double floor = k * std::sqrt(r.covariance_enu(0, 0) + r.covariance_enu(1, 1));
    below_floor += ir.hpl_ss < floor * (1.0 - 1e-6);
    if (truth) misleading += (r.position_enu - *truth).head<2>().norm() > ir.hpl_ss;
  };
  const RunSummary s = runDataset(ro);
  ASSERT_GT(keyframes, 10);
  EXPECT_EQ(levels, keyframes);
  EXPECT_EQ(below_floor, 0);
  EXPECT_EQ(misleading, 0);
  EXPECT_EQ(s.integrity.separation_bound.epochs, levels);
  EXPECT_EQ(s.integrity.separation_bound.misleading, 0);
}

TEST(SolutionSeparationRun, WhereThePairsAreMonitoredEachPairIsAModeAndTheLevelBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(25.0, false);
  RunOptions ro = separationRun(data, "run_ss_pairs");
  ro.estimator.integrity.risk.p_satellite = 3e-5;  // P(≥ 2 of ~38 satellites) ≈ 6e-7 > P_THRES
  int keyframes = 0, levels = 0, pair_counts = 0, misleading = 0, solved = 0;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!r.keyframe || !r.integrity.evaluated) return;
    ++keyframes;
    solved += r.status == estimator::EpochStatus::kOk || r.status == estimator::EpochStatus::kDegraded;
    const estimator::IntegrityReport& ir = r.integrity;
    if (!ir.separation_evaluated) return;
    ++levels;
    // Without the pairs, a few modes per satellite (at most 4 N + 3); with them C(N, 2) more.
    const int n = ir.num_satellites;
    pair_counts += n >= 6 && ir.separation_modes >= n * (n - 1) / 2 + n;
    EXPECT_TRUE(std::isfinite(ir.hpl_ss)) << ir.separation_modes;
    if (truth) misleading += (r.position_enu - *truth).head<2>().norm() > ir.hpl_ss;
  };
  const RunSummary s = runDataset(ro);
  ASSERT_GT(keyframes, 10);
  EXPECT_EQ(solved, keyframes);
  EXPECT_EQ(levels, keyframes);
  EXPECT_EQ(pair_counts, keyframes);
  EXPECT_EQ(misleading, 0);
  EXPECT_EQ(s.integrity.separation_bound.misleading, 0);
}

}  // namespace
}  // namespace imgiv::app
