// The I mode's steps starting inside an interval of the test window
// (IntegrityOptions::imu_step_inside_intervals) against the steps from its keyframes only (the
// default), on one short simulated sports field. The inside-interval subspace of a start holds
// any vector on that interval's pre-integrated rows plus the step continuing on the later
// intervals, so it contains the keyframe steps starting at either end of the interval: at every
// keyframe the bound of each mode with an IMU fault is at least the default's, and above it where
// an increment of one interval alone is worse than a step; the modes without an IMU fault and the
// estimate are unchanged, and neither bound is below the error.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../estimator/sim_dataset.h"
#include "keyframe_bounds.h"

namespace imgiv::app {
namespace {

using testing::KeyframeBounds;

std::map<long long, KeyframeBounds> modeBounds(const std::string& data, bool inside_intervals) {
  return testing::keyframeBounds(data, inside_intervals ? "run_inside" : "run_keyframes",
                                 [&](estimator::IntegrityOptions& io) { io.imu_step_inside_intervals = inside_intervals; });
}

TEST(ImuStepInsideIntervals, ContainsTheKeyframeStepsAndBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(30.0, true, "none", "_imu_inside");
  const auto inside = modeBounds(data, true);
  const auto keyframes = modeBounds(data, false);
  ASSERT_GT(inside.size(), 20u);
  ASSERT_EQ(inside.size(), keyframes.size());
  int i_finite = 0, i_above = 0;
  for (const auto& [t, in] : inside) {
    const KeyframeBounds& kf = keyframes.at(t);
    EXPECT_LT((in.position - kf.position).norm(), 1e-9) << t;
    EXPECT_LE(in.hpe, in.hpeb) << t;
    ASSERT_EQ(in.hpeb_of_mode.size(), kf.hpeb_of_mode.size()) << t;
    for (const auto& [mode, hpeb] : in.hpeb_of_mode) {
      const double before = kf.hpeb_of_mode.at(mode);
      if (!std::isfinite(before)) continue;
      if (mode.find('I') == std::string::npos) {
        EXPECT_DOUBLE_EQ(hpeb, before) << mode << " at " << t;
        continue;
      }
      EXPECT_GE(hpeb, before * (1.0 - 1e-9)) << mode << " at " << t;
      if (mode != "I") continue;
      ++i_finite;
      i_above += hpeb > before * (1.0 + 1e-6);
    }
  }
  ASSERT_GT(i_finite, 20);
  EXPECT_GT(i_above, i_finite / 2) << i_above << " of " << i_finite;
}

}  // namespace
}  // namespace imgiv::app
