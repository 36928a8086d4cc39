// The worst fault on one group of vision rows (row_group_subspace.h) against dense algebra on the
// toy window: for a feature (every row with its id) and a frame (the rows of one epoch), the slope
// is max_u (k_Jᵀu)² / ‖S̃_TJ u‖² = k_Jᵀ (S̃_TJᵀ S̃_TJ)⁻¹ k_J from the dense S̃; the bound without a
// solve is at least that; the monitor's max over the groups is at least every ratio of random
// directions in each group, attained by the dense argmax of the worst group, at least the largest
// single-row slope it replaces, and at most the all-rows slope.
#include <cmath>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/integrity/all_rows_subspace.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/row_group_subspace.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

namespace {

using imgiv::integrity::testing::ToyWindow;

// The vision rows of each landmark, then of each epoch (8 rows: 4 landmarks × 2).
std::vector<std::vector<int>> visionGroups(const ToyWindow& w, const std::vector<int>& vision, int n_landmarks) {
  std::vector<std::vector<int>> groups;
  const auto& info = w.system->rowInfo();
  for (int l = 0; l < n_landmarks; ++l) {
    groups.emplace_back();
    for (int r : vision)
      if (info[static_cast<std::size_t>(r)].id == l) groups.back().push_back(r);
  }
  const std::size_t per_epoch = 2 * static_cast<std::size_t>(n_landmarks);
  for (std::size_t f = 0; f * per_epoch < vision.size(); ++f)
    groups.emplace_back(vision.begin() + static_cast<long>(f * per_epoch), vision.begin() + static_cast<long>((f + 1) * per_epoch));
  return groups;
}

struct DenseGroup {
  Eigen::MatrixXd S_TJ, k;  // S̃ on (test rows, group rows); K on the group rows (3 × |J|)
};

DenseGroup denseOf(const ToyWindow& w, const std::vector<int>& test, const std::vector<int>& group) {
  const Eigen::MatrixXd K = w.G * w.Hinv * w.A.transpose();
  DenseGroup d;
  d.S_TJ.resize(static_cast<Eigen::Index>(test.size()), static_cast<Eigen::Index>(group.size()));
  d.k.resize(3, static_cast<Eigen::Index>(group.size()));
  for (std::size_t j = 0; j < group.size(); ++j) {
    d.k.col(static_cast<Eigen::Index>(j)) = K.col(group[j]);
    for (std::size_t i = 0; i < test.size(); ++i) d.S_TJ(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = w.S(test[i], group[j]);
  }
  return d;
}

double ratio(const DenseGroup& d, int q, const Eigen::VectorXd& u) { return std::abs(d.k.row(q).dot(u)) / (d.S_TJ * u).norm(); }

}  // namespace

TEST(RowGroupSubspace, EachGroupMatchesDenseAndItsBoundIsAbove) {
  for (const unsigned seed : {23u, 41u, 57u}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
    FusedAnalysis fa(*w->marginals, w->G);
    const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision);
    const auto groups = visionGroups(*w, vision, 4);
    ASSERT_EQ(groups.size(), 9u);
    for (const auto& g : groups) {
      const DenseGroup d = denseOf(*w, vision, g);
      const Eigen::MatrixXd D = d.S_TJ.transpose() * d.S_TJ;
      const RowGroupSlope exact = rowGroupSlope(fa, {g}, vision);
      ASSERT_EQ(exact.exact, 1);
      const Eigen::Vector3d bound = rowGroupSlopeBound(fa, g, vision);
      for (int q = 0; q < 3; ++q) {
        const Eigen::VectorXd k = d.k.row(q).transpose();
        const double dense = std::sqrt(k.dot(D.ldlt().solve(k)));
        EXPECT_NEAR(exact.slope[q], dense, 1e-6 * dense) << "axis " << q;
        EXPECT_GE(bound[q], dense * (1 - 1e-9)) << "axis " << q;
        // The dense argmax D⁻¹k attains it.
        EXPECT_NEAR(ratio(d, q, D.ldlt().solve(k)), dense, 1e-9 * dense) << "axis " << q;
      }
    }
  }
}

TEST(RowGroupSubspace, MaxOverGroupsBoundsEverySampledFault) {
  for (const unsigned seed : {23u, 41u}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
    FusedAnalysis fa(*w->marginals, w->G);
    const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision);
    const auto groups = visionGroups(*w, vision, 4);
    const RowGroupSlope all_groups = rowGroupSlope(fa, groups, vision);
    EXPECT_EQ(all_groups.exact + all_groups.bounded, 9);
    const Eigen::Vector3d single = fa.maxRowSlope(vision, vision);
    const Eigen::Vector3d all_rows = allRowsSlope(fa, vision).slope;
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01;
    for (int q = 0; q < 3; ++q) {
      double sampled = 0.0, worst_dense = 0.0;
      for (const auto& g : groups) {
        const DenseGroup d = denseOf(*w, vision, g);
        const Eigen::MatrixXd D = d.S_TJ.transpose() * d.S_TJ;
        const Eigen::VectorXd k = d.k.row(q).transpose();
        worst_dense = std::max(worst_dense, std::sqrt(k.dot(D.ldlt().solve(k))));
        for (int i = 0; i < 5000; ++i) {
          const Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(static_cast<Eigen::Index>(g.size()), [&] { return n01(rng); });
          sampled = std::max(sampled, ratio(d, q, u));
        }
      }
      EXPECT_NEAR(all_groups.slope[q], worst_dense, 1e-6 * worst_dense) << "axis " << q;
      EXPECT_GE(all_groups.slope[q], sampled * (1 - 1e-9)) << "axis " << q;
      EXPECT_GE(all_groups.slope[q], single[q] * (1 - 1e-9)) << "axis " << q;
      EXPECT_LE(all_groups.slope[q], all_rows[q] * (1 + 1e-9)) << "axis " << q;
    }
  }
}

// A group over exact_limit rows takes the bound of a test over the group alone: k_Jᵀ (S̃_JJ²)⁻¹ k_J
// from the dense S̃, at least the exact slope against the whole test.
TEST(RowGroupSubspace, LargeGroupTakesTheBoundOfItsOwnTest) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision);
  const std::vector<int> frame(vision.end() - 8, vision.end());
  const RowGroupSlope big = rowGroupSlope(fa, {frame}, vision, 4);
  ASSERT_EQ(big.large_groups, 1);
  const RowGroupSlope exact = rowGroupSlope(fa, {frame}, vision);
  const DenseGroup own = denseOf(*w, frame, frame);
  const Eigen::MatrixXd D = own.S_TJ * own.S_TJ;
  for (int q = 0; q < 3; ++q) {
    const Eigen::VectorXd k = own.k.row(q).transpose();
    const double dense = std::sqrt(k.dot(D.ldlt().solve(k)));
    EXPECT_NEAR(big.slope[q], dense, 1e-6 * dense) << "axis " << q;
    EXPECT_GE(big.slope[q], exact.slope[q] * (1 - 1e-9)) << "axis " << q;
  }
}

// By default a group of up to one Gram chunk (32 rows: a satellite over 16 keyframes) is solved
// exactly against the whole test, and only a larger one takes the bound of its own test.
TEST(RowGroupSubspace, AGroupOfOneGramChunkIsExactAndALargerOneBounded) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision);
  ASSERT_EQ(vision.size(), 40u);
  const std::vector<int> three_frames(vision.begin(), vision.begin() + 24);
  const RowGroupSlope chunk = rowGroupSlope(fa, {three_frames}, vision);
  EXPECT_EQ(chunk.exact, 1);
  EXPECT_EQ(chunk.large_groups, 0);
  const DenseGroup d = denseOf(*w, vision, three_frames);
  const Eigen::MatrixXd D = d.S_TJ.transpose() * d.S_TJ;
  for (int q = 0; q < 3; ++q) {
    const Eigen::VectorXd k = d.k.row(q).transpose();
    const double dense = std::sqrt(k.dot(D.ldlt().solve(k)));
    EXPECT_NEAR(chunk.slope[q], dense, 1e-6 * dense) << "axis " << q;
  }
  const std::vector<int> five_frames(vision.begin(), vision.begin() + 33);
  EXPECT_EQ(rowGroupSlope(fa, {five_frames}, vision).large_groups, 1);
}

// In the monitor: with row_groups the vision block takes the groups' max slope.
TEST(RowGroupSubspace, MonitorTakesTheGroupsSlope) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  auto [alloc, specs] = imgiv::integrity::testing::toyMonitor(fa);
  const EpochIntegrity by_row = evaluateFused(fa, specs, alloc, 6.0);
  specs[2].row_groups = visionGroups(*w, specs[2].test_rows, 4);
  const EpochIntegrity grouped = evaluateFused(fa, specs, alloc, 6.0);
  const RowGroupSlope s = rowGroupSlope(fa, specs[2].row_groups, specs[2].test_rows);
  for (int q = 0; q < 3; ++q) {
    EXPECT_EQ(grouped.terms[2].max_slope[q], s.slope[q]) << q;
    EXPECT_GT(grouped.terms[2].max_slope[q], by_row.terms[2].max_slope[q]) << q;
    EXPECT_EQ(grouped.terms[0].max_slope[q], by_row.terms[0].max_slope[q]) << q;
  }
}

// The monitor's reported worst fault among a block's row groups (EpochIntegrity::worst_groups),
// for the GNSS block's satellites (each satellite's rows of the window: pseudorange and Doppler)
// and the vision block's features and frames: its u pushed through the dense S̃ and K attains
// the reported slope, which is the groups' horizontal max slope, and no random direction on any
// group's rows does better.
TEST(RowGroupSubspace, ReportedWorstGroupFaultAttainsTheSlopeAndBeatsRandomOnes) {
  for (const unsigned seed : {23u, 41u}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, seed);
    FusedAnalysis fa(*w->marginals, w->G);
    auto [alloc, specs] = imgiv::integrity::testing::toyMonitor(fa);
    const auto& info = w->system->rowInfo();
    std::map<std::int64_t, std::vector<int>> by_satellite;
    for (int r : specs[0].test_rows) by_satellite[info[static_cast<std::size_t>(r)].id].push_back(r);
    for (const auto& [sat, rows] : by_satellite) specs[0].row_groups.push_back(rows);
    ASSERT_GE(specs[0].row_groups.size(), 4u);
    specs[2].row_groups = visionGroups(*w, specs[2].test_rows, 4);
    const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 6.0);
    ASSERT_EQ(ei.worst_groups.size(), 3u);
    EXPECT_EQ(ei.worst_groups[1].group, -1);  // no groups in the IMU block
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01;
    for (std::size_t b : {std::size_t{0}, std::size_t{2}}) {
      const WorstGroupFault& worst = ei.worst_groups[b];
      const auto& groups = specs[b].row_groups;
      const auto& test = specs[b].test_rows;
      ASSERT_GE(worst.group, 0) << b;
      ASSERT_TRUE(worst.axis == 0 || worst.axis == 1) << b;
      EXPECT_EQ(worst.fault.rows, groups[static_cast<std::size_t>(worst.group)]) << b;
      EXPECT_NEAR(worst.fault.values.norm(), 1.0, 1e-12) << b;
      const double horizontal = rowGroupSlope(fa, groups, test).slope.head<2>().maxCoeff();
      EXPECT_NEAR(worst.slope, horizontal, 1e-12 * horizontal) << b;
      const DenseGroup dw = denseOf(*w, test, worst.fault.rows);
      EXPECT_NEAR(ratio(dw, worst.axis, worst.fault.values), worst.slope, 1e-7 * worst.slope) << b;
      double sampled = 0.0;
      for (const auto& g : groups) {
        const DenseGroup d = denseOf(*w, test, g);
        for (int i = 0; i < 3000; ++i) {
          const Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(static_cast<Eigen::Index>(g.size()), [&] { return n01(rng); });
          for (int q = 0; q < 2; ++q) sampled = std::max(sampled, ratio(d, q, u));
        }
      }
      EXPECT_GE(worst.slope, sampled * (1 - 1e-9)) << b;
      EXPECT_GT(sampled, 0.5 * worst.slope) << b;  // the search is in the right range
    }
  }
}

// A satellite's group over all its rows of the window while the GNSS test holds the last three
// epochs only (the estimator's satellite_fault_over_window: older rows move the solution without
// being tested). Against dense algebra, with and without the satellites' bias states: the slope
// is √(k_Jᵀ (S̃_TJᵀ S̃_TJ)⁻¹ k_J) with T the test rows and J the satellite's ten rows (solved
// exactly also when J is over the size limit of exact solves), the bound
// without a solve is at least that, no random direction on J (3000, and 3000 within 0.1 % of the argmax)
// beats it, and the monitor's reported
// worst fault lies on the whole group and attains the groups' horizontal max. The older rows
// matter: the slope over J is above that over J ∩ T.
TEST(RowGroupSubspace, SatelliteOverTheWindowAgainstATestOfTheNewestEpochs) {
  for (const bool biases : {false, true}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 29, 3.0, biases);
    FusedAnalysis fa(*w->marginals, w->G);
    auto [alloc, specs] = imgiv::integrity::testing::toyMonitor(fa);
    const std::vector<int> gnss = fa.rowsOf(SensorBlock::kGnss);
    ASSERT_EQ(gnss.size(), 5u * 12u);  // per epoch six pseudoranges and six Dopplers
    const std::vector<int> test(gnss.begin() + 2 * 12, gnss.end());
    const auto& info = w->system->rowInfo();
    std::map<std::int64_t, std::vector<int>> window_rows, test_rows_of;
    for (int r : gnss) window_rows[info[static_cast<std::size_t>(r)].id].push_back(r);
    for (int r : test) test_rows_of[info[static_cast<std::size_t>(r)].id].push_back(r);
    specs[0].test_rows = test;
    for (const auto& [sat, rows] : window_rows) specs[0].row_groups.push_back(rows);
    ASSERT_EQ(specs[0].row_groups.size(), 6u);
    std::mt19937 rng(biases ? 7u : 8u);
    std::normal_distribution<double> n01;
    double worst_dense = 0.0;
    int larger_than_tested_part = 0;
    for (const auto& [sat, group] : window_rows) {
      ASSERT_EQ(group.size(), 10u);
      const DenseGroup d = denseOf(*w, test, group);
      const Eigen::MatrixXd D = d.S_TJ.transpose() * d.S_TJ;
      const RowGroupSlope exact = rowGroupSlope(fa, {group}, test);
      ASSERT_EQ(exact.exact, 1);
      // Over exact_limit rows it is still solved exactly: a test over the group alone would test
      // its older rows, which the block's test does not.
      const RowGroupSlope over_limit = rowGroupSlope(fa, {group}, test, 4);
      EXPECT_EQ(over_limit.large_groups, 0);
      EXPECT_EQ(over_limit.slope, exact.slope);
      const Eigen::Vector3d bound = rowGroupSlopeBound(fa, group, test);
      const Eigen::Vector3d tested_part = rowGroupSlope(fa, {test_rows_of.at(sat)}, test).slope;
      for (int q = 0; q < 3; ++q) {
        const Eigen::VectorXd k = d.k.row(q).transpose();
        const Eigen::VectorXd argmax = D.ldlt().solve(k);
        const double dense = std::sqrt(k.dot(argmax));
        if (q < 2) worst_dense = std::max(worst_dense, dense);
        EXPECT_NEAR(exact.slope[q], dense, 1e-6 * dense) << sat << " axis " << q;
        EXPECT_GE(bound[q], dense * (1 - 1e-9)) << sat << " axis " << q;
        EXPECT_NEAR(ratio(d, q, argmax), dense, 1e-9 * dense) << sat << " axis " << q;
        // Random directions on J, and near the argmax (within 0.1 % of its length): none beats the
        // slope, and the search near the argmax comes close to it.
        double sampled = 0.0, near = 0.0;
        for (int i = 0; i < 3000; ++i) {
          const Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(10, [&] { return n01(rng); });
          sampled = std::max(sampled, ratio(d, q, u));
          near = std::max(near, ratio(d, q, argmax + 1e-3 * argmax.norm() / std::sqrt(10.0) * u));
        }
        EXPECT_GE(exact.slope[q], std::max(sampled, near) * (1 - 1e-9)) << sat << " axis " << q;
        EXPECT_GT(near, 0.8 * exact.slope[q]) << sat << " axis " << q;
        larger_than_tested_part += exact.slope[q] > tested_part[q] * (1 + 1e-6);
      }
    }
    EXPECT_GT(larger_than_tested_part, 9) << "of 18 axes";
    const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 6.0);
    const WorstGroupFault& worst = ei.worst_groups[0];
    ASSERT_GE(worst.group, 0);
    EXPECT_EQ(worst.fault.rows, specs[0].row_groups[static_cast<std::size_t>(worst.group)]);
    EXPECT_NEAR(worst.slope, worst_dense, 1e-6 * worst_dense);
    EXPECT_NEAR(ratio(denseOf(*w, test, worst.fault.rows), worst.axis, worst.fault.values), worst.slope, 1e-7 * worst.slope);
  }
}
