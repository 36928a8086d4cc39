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

#include "imgiv/app/dataset_runner.h"
#include "../estimator/sim_dataset.h"

namespace imgiv::app {
namespace {

struct KeyframeBound {
  double hpeb_g = 0.0, hpeb = 0.0, hpe = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

std::map<long long, KeyframeBound> gModeBounds(const std::string& data, bool single_rows) {
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.dataset = data;
  ro.out_dir = data + (single_rows ? "/run_single_rows" : "/run_groups");
  ro.estimator.integrity.enabled = true;
  ro.estimator.integrity.satellite_fault_single_rows = single_rows;
  std::map<long long, KeyframeBound> out;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!r.keyframe || !r.integrity.evaluated || !truth) return;
    KeyframeBound& b = out[std::llround(r.t_s * 10.0)];
    for (const estimator::ModePebReport& m : r.integrity.modes)
      if (m.mode == "G") b.hpeb_g = m.hpeb;
    b.hpeb = r.integrity.hpeb;
    b.hpe = (r.position_enu - *truth).head<2>().norm();
    b.position = r.position_enu;
  };
  runDataset(ro);
  return out;
}

TEST(SatelliteFaultGroups, TheGBoundContainsTheSingleRowsAndBiasAndBoundsTheError) {
  const std::string data = estimator::testing::simulatedDataset(30.0, false, "none", "_satgroups");
  const auto groups = gModeBounds(data, false);
  const auto single = gModeBounds(data, true);
  ASSERT_GT(groups.size(), 20u);
  ASSERT_EQ(groups.size(), single.size());
  int above = 0, finite = 0;
  for (const auto& [t, g] : groups) {
    const KeyframeBound& s = single.at(t);
    EXPECT_LT((g.position - s.position).norm(), 1e-9) << t;
    EXPECT_LE(g.hpe, g.hpeb) << t;
    if (!std::isfinite(s.hpeb_g)) continue;
    ++finite;
    EXPECT_GE(g.hpeb_g, s.hpeb_g * (1.0 - 1e-9)) << t;
    above += g.hpeb_g > s.hpeb_g * (1.0 + 1e-6);
  }
  ASSERT_GT(finite, 20);
  // A multi-epoch satellite fault of free shape is worse than its constant bias at most keyframes.
  EXPECT_GT(above, finite / 2) << above << " of " << finite;
}

}  // namespace
}  // namespace imgiv::app
