// The G mode's satellite fault as any vector on one satellite's pseudorange and Doppler rows of
// the test window (the default) against the former single rows and constant bias
// (IntegrityOptions::satellite_fault_single_rows), on one short simulated sports field: the
// default's hypotheses contain the former ones, so its G bound is at least theirs at every
// keyframe and above it where a shape other than a constant bias is worse (a ramp, a step
// inside the window); the estimate itself is the same, and neither bound is below the error.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../estimator/sim_dataset.h"
#include "keyframe_bounds.h"

namespace imgiv::app {
namespace {

using testing::KeyframeBounds;

std::map<long long, KeyframeBounds> gModeBounds(const std::string& data, bool single_rows) {
  return testing::keyframeBounds(data, single_rows ? "run_single_rows" : "run_groups",
                                 [&](estimator::IntegrityOptions& io) { io.satellite_fault_single_rows = single_rows; });
}

TEST(SatelliteFaultGroups, TheGBoundContainsTheSingleRowsAndBiasAndBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(30.0, false, "none", "_satgroups");
  const auto groups = gModeBounds(data, false);
  const auto single = gModeBounds(data, true);
  ASSERT_GT(groups.size(), 20u);
  ASSERT_EQ(groups.size(), single.size());
  int above = 0, finite = 0;
  for (const auto& [t, g] : groups) {
    const KeyframeBounds& s = single.at(t);
    EXPECT_LT((g.position - s.position).norm(), 1e-9) << t;
    EXPECT_LE(g.hpe, g.hpeb) << t;
    const double g_groups = g.modeHpeb("G"), g_single = s.modeHpeb("G");
    if (!std::isfinite(g_single)) continue;
    ++finite;
    EXPECT_GE(g_groups, g_single * (1.0 - 1e-9)) << t;
    above += g_groups > g_single * (1.0 + 1e-6);
  }
  ASSERT_GT(finite, 20);
  // A multi-epoch satellite fault of free shape is worse than its constant bias at most keyframes.
  EXPECT_GT(above, finite / 2) << above << " of " << finite;
}

}  // namespace
}  // namespace imgiv::app
