// Where the I mode's steps start (IntegrityOptions::imu_step_starts), on one short simulated
// sports field: at the keyframes of the test window only, also at every IMU sample inside its
// intervals (the default), or also any change of one interval's increments. Each set holds the
// one before it: the steps from a sample include those from the interval's ends (its first
// sample, and its last one continued: the next keyframe's), and any step from a sample changes
// the interval's increments only. So at every keyframe the bound of each mode with an IMU fault
// is ordered keyframes ≤ samples ≤ interval increments, strictly above the keyframes' where a
// step from inside an interval is worse; the modes without an IMU fault and the estimate are
// unchanged, and no bound is below the error. With ramps (IntegrityOptions::imu_fault_ramps)
// each set holds its steps, and the sets keep their order: the step and ramp from a keyframe
// are the first sample's member, and an interval's increments with the later steps and ramps
// hold every member of the interval.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../estimator/sim_dataset.h"
#include "keyframe_bounds.h"

namespace imgiv::app {
namespace {

using estimator::ImuStepStarts;
using testing::KeyframeBounds;

std::map<long long, KeyframeBounds> modeBounds(const std::string& data, ImuStepStarts starts, const std::string& name,
                                               bool ramps = false) {
  return testing::keyframeBounds(data, name, [&](estimator::IntegrityOptions& io) {
    io.imu_step_starts = starts;
    io.imu_fault_ramps = ramps;
  });
}

struct Above {
  int finite = 0, above = 0;
};

// b's bounds against a's at every keyframe: ≥ for the modes with an IMU fault, equal for the
// others; the I mode's count of keyframes where b is finite and strictly above a.
Above expectContains(const std::map<long long, KeyframeBounds>& b, const std::map<long long, KeyframeBounds>& a) {
  Above out;
  EXPECT_EQ(b.size(), a.size());
  for (const auto& [t, in] : b) {
    const KeyframeBounds& kf = a.at(t);
    EXPECT_LT((in.position - kf.position).norm(), 1e-9) << t;
    EXPECT_LE(in.hpe, in.hpeb) << t;
    EXPECT_EQ(in.hpeb_of_mode.size(), kf.hpeb_of_mode.size()) << t;
    for (const auto& [mode, hpeb] : in.hpeb_of_mode) {
      const double before = kf.modeHpeb(mode);
      if (!std::isfinite(before)) continue;
      if (mode.find('I') == std::string::npos) {
        EXPECT_DOUBLE_EQ(hpeb, before) << mode << " at " << t;
        continue;
      }
      // Equal slopes from different Grams (a member's, a larger basis') agree to about 1e-8.
      EXPECT_GE(hpeb, before * (1.0 - 1e-8)) << mode << " at " << t << ": " << (hpeb - before) / before;
      if (mode != "I") continue;
      ++out.finite;
      out.above += hpeb > before * (1.0 + 1e-6);
    }
  }
  return out;
}

TEST(ImuStepStarts, EachSetContainsTheOneBeforeAndBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(30.0, true, "none", "_imu_starts");
  const auto keyframes = modeBounds(data, ImuStepStarts::kKeyframes, "run_keyframes");
  const auto samples = modeBounds(data, ImuStepStarts::kSamples, "run_samples");
  const auto increments = modeBounds(data, ImuStepStarts::kIntervalIncrements, "run_increments");
  ASSERT_GT(keyframes.size(), 20u);
  const Above s = expectContains(samples, keyframes);
  const Above i = expectContains(increments, samples);
  ASSERT_GT(s.finite, 20);
  EXPECT_GT(s.above, s.finite / 2) << s.above << " of " << s.finite;
  EXPECT_GT(i.above, i.finite / 2) << i.above << " of " << i.finite;

  const auto keyframe_ramps = modeBounds(data, ImuStepStarts::kKeyframes, "run_keyframe_ramps", true);
  const auto sample_ramps = modeBounds(data, ImuStepStarts::kSamples, "run_sample_ramps", true);
  const auto increment_ramps = modeBounds(data, ImuStepStarts::kIntervalIncrements, "run_increment_ramps", true);
  const Above rk = expectContains(keyframe_ramps, keyframes);
  const Above rs = expectContains(sample_ramps, samples);
  expectContains(increment_ramps, increments);
  expectContains(sample_ramps, keyframe_ramps);
  expectContains(increment_ramps, sample_ramps);
  EXPECT_GT(rk.above, rk.finite / 2) << rk.above << " of " << rk.finite;
  EXPECT_GT(rs.above, rs.finite / 2) << rs.above << " of " << rs.finite;
}

}  // namespace
}  // namespace imgiv::app
