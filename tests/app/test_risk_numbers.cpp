// The risk numbers move the bounds only: on one simulated sports field with a GNSS and an IMU
// fault (exclusion on), the monitor at the paper's P_HMI 1e-7 and at 1e-3 (unallocated budget 5 %
// of each, the paper's priors, as imgiv sweep --p-hmi sets them) gives the same estimate at
// every keyframe, since the tests and exclusions read P_FA only, and at 1e-7 every mode of 1e-3
// is there with a bound at least as large (a smaller conditional risk, so a larger K and
// missed-detection non-centrality: RiskAllocation's
// ASmallerPHmiGivesEachModeASmallerShareAndWithTheSamePairsNoFewerModes). So a run without an
// error above the bound at 1e-3 has none at 1e-7.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../estimator/sim_dataset.h"
#include "keyframe_bounds.h"

namespace imgiv::app {
namespace {

std::map<long long, testing::KeyframeBounds> boundsAt(const std::string& data, double p_hmi, const std::string& name) {
  return testing::keyframeBounds(data, name, [&](estimator::IntegrityOptions& io) {
    io.risk = integrity::RiskConfig::paper();
    io.risk.p_hmi = p_hmi;
    io.risk.unallocated_budget = 0.05 * p_hmi;
  });
}

TEST(RiskNumbers, ASmallerPHmiMovesNoEstimateAndRaisesEveryModesBound) {
  const std::string data = estimator::testing::simulatedDataset(30.0, true, "gnss+imu", "_risk_numbers");
  const auto large = boundsAt(data, 1e-3, "run_1e-3");
  const auto paper = boundsAt(data, 1e-7, "run_1e-7");
  ASSERT_GT(large.size(), 20u);
  ASSERT_EQ(paper.size(), large.size());
  int compared = 0;
  for (const auto& [t, p] : paper) {
    const testing::KeyframeBounds& l = large.at(t);
    EXPECT_LT((p.position - l.position).norm(), 1e-12) << t;
    EXPECT_GE(p.hpeb, l.hpeb * (1.0 - 1e-12)) << t;
    for (const auto& [mode, hpeb] : l.hpeb_of_mode) {
      if (std::isnan(hpeb)) continue;
      const double at_paper = p.modeHpeb(mode);
      ASSERT_FALSE(std::isnan(at_paper)) << mode << " monitored at 1e-3 and not at 1e-7, at " << t;
      EXPECT_GE(at_paper, hpeb * (1.0 - 1e-12)) << mode << " at " << t;
      compared += std::isfinite(hpeb);
    }
  }
  EXPECT_GT(compared, 100);
}

}  // namespace
}  // namespace imgiv::app
