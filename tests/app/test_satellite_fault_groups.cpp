// The G mode's satellite fault as any vector on one satellite's pseudorange and Doppler rows of
// the test window (the default) against the former single rows and constant bias
// (IntegrityOptions::satellite_fault_single_rows), on one short simulated sports field: the
// default's hypotheses contain the former ones, so its G bound is at least theirs at every
// keyframe and above it where a shape other than a constant bias is worse (a ramp, a step
// inside the window); the estimate itself is the same, and neither bound is below the error.
// With satellite_fault_over_window the groups hold the satellite's older rows of the smoother's
// window too: a superset of the test window's groups and of the constant bias over the window
// (satellite_bias_over_window), so its G bound is at least both at every keyframe.
// With satellite_fault_persisting the G mode adds the faults that started at an older keyframe
// and persist: they contain the constant bias over the window and lie in the group over the
// window, so that G bound is between the test window's (and the bias's) and the over-window one,
// and it stays finite where the over-window one is not.
// With a test window of its own for the GNSS block (gnss_window_epochs), the GNSS test is the one
// of that many keyframes and the IMU test the one of M; by default, of the whole window.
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

// The bounds with the GNSS test over the newest M keyframes, as the IMU and vision tests (whatever
// the default GNSS window): the satellites then have rows older than the test window, which the
// hypotheses below differ on.
std::map<long long, KeyframeBounds> boundsWithOlderRows(const std::string& data, const std::string& run_name,
                                                        void (*configure)(estimator::IntegrityOptions&)) {
  return testing::keyframeBounds(data, run_name, [&](estimator::IntegrityOptions& io) {
    io.gnss_window_epochs = io.window_epochs;
    configure(io);
  });
}

TEST(SatelliteFaultGroups, TheGroupOverTheWindowContainsTheTestWindowsAndTheBiasOverTheWindow) {
  const std::string data = estimator::testing::simulatedDataset(30.0, false, "none", "_satgroups");
  const auto test_window = boundsWithOlderRows(data, "run_groups_5", [](estimator::IntegrityOptions&) {});
  const auto over_window = boundsWithOlderRows(
      data, "run_over_window", [](estimator::IntegrityOptions& io) { io.satellite_fault_over_window = true; });
  const auto bias_over_window = boundsWithOlderRows(
      data, "run_bias_over_window", [](estimator::IntegrityOptions& io) { io.satellite_bias_over_window = true; });
  ASSERT_EQ(over_window.size(), test_window.size());
  ASSERT_EQ(over_window.size(), bias_over_window.size());
  int above = 0, finite = 0;
  for (const auto& [t, o] : over_window) {
    EXPECT_LT((o.position - test_window.at(t).position).norm(), 1e-9) << t;
    EXPECT_LE(o.hpe, o.hpeb) << t;
    const double g_over = o.modeHpeb("G"), g_test = test_window.at(t).modeHpeb("G"),
                 g_bias = bias_over_window.at(t).modeHpeb("G");
    if (!std::isfinite(g_test) || !std::isfinite(g_bias)) continue;
    ++finite;
    EXPECT_GE(g_over, g_test * (1.0 - 1e-9)) << t;
    EXPECT_GE(g_over, g_bias * (1.0 - 1e-9)) << t;
    above += g_over > std::max(g_test, g_bias) * (1.0 + 1e-6);
  }
  ASSERT_GT(finite, 20);
  EXPECT_GT(above, 0) << "of " << finite;
}

TEST(SatelliteFaultGroups, ThePersistingFaultLiesBetweenTheTestWindowsGroupsAndTheGroupOverTheWindow) {
  const std::string data = estimator::testing::simulatedDataset(30.0, false, "none", "_satgroups");
  const auto test_window = boundsWithOlderRows(data, "run_groups_5", [](estimator::IntegrityOptions&) {});
  const auto persisting = boundsWithOlderRows(
      data, "run_persisting", [](estimator::IntegrityOptions& io) { io.satellite_fault_persisting = true; });
  const auto over_window = boundsWithOlderRows(
      data, "run_over_window", [](estimator::IntegrityOptions& io) { io.satellite_fault_over_window = true; });
  const auto bias_over_window = boundsWithOlderRows(
      data, "run_bias_over_window", [](estimator::IntegrityOptions& io) { io.satellite_bias_over_window = true; });
  ASSERT_EQ(persisting.size(), test_window.size());
  int above = 0, finite = 0, over_infinite = 0;
  for (const auto& [t, p] : persisting) {
    EXPECT_LT((p.position - test_window.at(t).position).norm(), 1e-9) << t;
    EXPECT_LE(p.hpe, p.hpeb) << t;
    const double g_p = p.modeHpeb("G"), g_test = test_window.at(t).modeHpeb("G"),
                 g_bias = bias_over_window.at(t).modeHpeb("G"), g_over = over_window.at(t).modeHpeb("G");
    if (!std::isfinite(g_test) || !std::isfinite(g_bias)) continue;
    ++finite;
    EXPECT_TRUE(std::isfinite(g_p)) << t;
    EXPECT_GE(g_p, std::max(g_test, g_bias) * (1.0 - 1e-9)) << t;
    EXPECT_LE(g_p, g_over * (1.0 + 1e-9)) << t;
    above += g_p > std::max(g_test, g_bias) * (1.0 + 1e-6);
    over_infinite += !std::isfinite(g_over);
  }
  ASSERT_GT(finite, 20);
  EXPECT_GT(above, 0) << "of " << finite;
  EXPECT_GT(over_infinite, 0) << "of " << finite;
}

// Each block's first test (before any exclusion) at every evaluated keyframe, by keyframe time.
std::map<long long, std::map<std::string, estimator::BlockTestReport>> firstTests(
    const std::string& data, const std::string& run_name, int window_epochs, int gnss_window_epochs) {
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.dataset = data;
  ro.out_dir = data + "/" + run_name;
  ro.estimator.integrity.enabled = true;
  ro.estimator.integrity.exclusion = false;
  ro.estimator.integrity.window_epochs = window_epochs;
  ro.estimator.integrity.gnss_window_epochs = gnss_window_epochs;
  std::map<long long, std::map<std::string, estimator::BlockTestReport>> out;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d*) {
    if (!r.keyframe || !r.integrity.evaluated) return;
    for (const estimator::BlockTestReport& t : r.integrity.first_tests) out[std::llround(r.t_s * 10.0)][t.block] = t;
  };
  runDataset(ro);
  return out;
}

void expectSameTest(const estimator::BlockTestReport& a, const estimator::BlockTestReport& b, long long t) {
  EXPECT_EQ(a.dof, b.dof) << a.block << " " << t;
  EXPECT_NEAR(a.statistic, b.statistic, 1e-9 * (1.0 + b.statistic)) << a.block << " " << t;
  if (std::isinf(b.threshold))  // no degree of freedom
    EXPECT_EQ(a.threshold, b.threshold) << a.block << " " << t;
  else
    EXPECT_NEAR(a.threshold, b.threshold, 1e-9 * (1.0 + b.threshold)) << a.block << " " << t;
}

// The GNSS block's own test window (IntegrityOptions::gnss_window_epochs): the GNSS test over 10
// keyframes is the one that a 10-keyframe window of every block gives, and the IMU test stays the
// 5-keyframe one; over more keyframes the GNSS test has more degrees of freedom. The default (0)
// is the GNSS test over every GNSS row the smoother's window holds: that of a GNSS window longer
// than the run, which is the 10 keyframes' test plus the process rows of the error states that
// stay in the window after their keyframes left it.
TEST(SatelliteFaultGroups, TheGnssTestWindowMovesTheGnssTestAlone) {
  const std::string data = estimator::testing::simulatedDataset(30.0, false, "none", "_satgroups");
  const auto both5 = firstTests(data, "run_windows_5", 5, 5);
  const auto gnss10 = firstTests(data, "run_windows_5_10", 5, 10);
  const auto both10 = firstTests(data, "run_windows_10", 10, 10);
  const auto by_default = firstTests(data, "run_windows_5_default", 5, 0);
  const auto every_row = firstTests(data, "run_windows_5_1000", 5, 1000);
  ASSERT_GT(gnss10.size(), 20u);
  ASSERT_EQ(gnss10.size(), both5.size());
  ASSERT_EQ(gnss10.size(), both10.size());
  ASSERT_EQ(gnss10.size(), by_default.size());
  ASSERT_EQ(gnss10.size(), every_row.size());
  int more_dof = 0;
  for (const auto& [t, tests] : gnss10) {
    ASSERT_TRUE(tests.count("gnss") && tests.count("imu")) << t;
    expectSameTest(tests.at("gnss"), both10.at(t).at("gnss"), t);
    expectSameTest(tests.at("imu"), both5.at(t).at("imu"), t);
    expectSameTest(by_default.at(t).at("gnss"), every_row.at(t).at("gnss"), t);
    expectSameTest(by_default.at(t).at("imu"), tests.at("imu"), t);
    EXPECT_GE(by_default.at(t).at("gnss").dof, tests.at("gnss").dof) << t;
    more_dof += tests.at("gnss").dof > both5.at(t).at("gnss").dof;
  }
  // Past the first 5 keyframes the window holds more than the 5 newest.
  EXPECT_GT(more_dof, static_cast<int>(gnss10.size()) - 6);
}

}  // namespace
}  // namespace imgiv::app
