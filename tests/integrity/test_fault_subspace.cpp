// The worst fault of a subspace (fault_subspace.h) against dense algebra on the toy window and a
// brute-force search over random directions of the subspace: the reported slope is at least every
// sampled ratio |(K u)_q| / √d_u, and its argmax attains it.
#include <cmath>
#include <iostream>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/integrity/fault_subspace.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

namespace {

struct Dense {
  Eigen::MatrixXd U, KU, D;
};

Dense denseOf(const imgiv::integrity::testing::ToyWindow& w, const std::vector<FaultDirection>& basis, const std::vector<int>& test_rows) {
  Dense d;
  const Eigen::Index m = w.A.rows();
  d.U = Eigen::MatrixXd::Zero(m, static_cast<Eigen::Index>(basis.size()));
  for (std::size_t j = 0; j < basis.size(); ++j)
    for (std::size_t i = 0; i < basis[j].rows.size(); ++i)
      d.U(basis[j].rows[i], static_cast<Eigen::Index>(j)) += basis[j].values[static_cast<Eigen::Index>(i)];
  d.KU = w.G * w.Hinv * w.A.transpose() * d.U;
  const Eigen::MatrixXd SU = w.S * d.U;
  Eigen::MatrixXd SUt(static_cast<Eigen::Index>(test_rows.size()), d.U.cols());
  for (std::size_t i = 0; i < test_rows.size(); ++i) SUt.row(static_cast<Eigen::Index>(i)) = SU.row(test_rows[i]);
  d.D = SUt.transpose() * SUt;
  return d;
}

// Random whitened directions on rows (several shapes), and one that is the sum of the first two.
std::vector<FaultDirection> randomBasis(const std::vector<int>& rows, int p, std::mt19937& rng, bool dependent) {
  std::normal_distribution<double> n01;
  std::vector<FaultDirection> basis(static_cast<std::size_t>(p));
  for (auto& f : basis) {
    f.rows = rows;
    f.values = Eigen::VectorXd::NullaryExpr(static_cast<Eigen::Index>(rows.size()), [&] { return n01(rng); });
  }
  if (dependent) basis.push_back(sumOfFaults(basis[0], basis[1]));
  return basis;
}

}  // namespace

// The Gram matrix of faults whose rows differ (single test rows, satellites' biases, a direction
// on rows outside the test): D_ab = (S̃u_a)ᵀ(S̃u_b) over the test rows against dense algebra, where
// a test row is a fault row of some faults and not of others; and a subspace of more directions
// than one chunk of solves (the pairwise sums) against the same.
TEST(FaultSubspace, GramOfFaultsOnDifferentRowsMatchesDense) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 13, 3.0, true);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> gnss = fa.rowsOf(SensorBlock::kGnss);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  std::mt19937 rng(11);
  std::vector<FaultDirection> faults;
  for (std::size_t i = 0; i < gnss.size() && faults.size() < 5; i += 3) faults.push_back(unitRowFault(gnss[i]));
  std::map<int, std::vector<int>> by_sat;
  for (int r : gnss)
    if (w->system->rowInfo()[static_cast<std::size_t>(r)].id >= 0) by_sat[w->system->rowInfo()[static_cast<std::size_t>(r)].id].push_back(r);
  for (auto it = by_sat.begin(); it != by_sat.end() && faults.size() < 7; ++it)
    faults.push_back(constantBiasFault(*w->system, it->second));
  const std::vector<FaultDirection> off_test = randomBasis(imu, 1, rng, false);
  faults.push_back(off_test[0]);
  const FaultGram g = fa.faultGram(faults, gnss);
  const Dense d = denseOf(*w, faults, gnss);
  EXPECT_LT((g.noncentrality - d.D).norm(), 1e-9 * d.D.norm());
  EXPECT_LT((g.effects - d.KU).norm(), 1e-9 * d.KU.norm());

  std::vector<FaultDirection> many;
  for (std::size_t i = 0; i < gnss.size() && many.size() < FusedAnalysis::kGramFaults + 8; ++i)
    many.push_back(unitRowFault(gnss[i]));
  ASSERT_GT(many.size(), FusedAnalysis::kGramFaults);
  EXPECT_THROW(fa.faultGram(many, gnss), std::invalid_argument);
  const SubspaceSlope s = subspaceSlope(fa, many, gnss);
  const Dense dm = denseOf(*w, many, gnss);
  EXPECT_LT((s.noncentrality - dm.D).norm(), 1e-8 * dm.D.norm());
}

TEST(FaultSubspace, WorstDirectionBoundsEverySampledDirection) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 23);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  const std::vector<int> gnss = fa.rowsOf(SensorBlock::kGnss);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  for (const bool dependent : {false, true}) {
    // A 4-dimensional subspace on the IMU rows, tested by the IMU block and by the GNSS block.
    const std::vector<FaultDirection> basis = randomBasis(imu, 4, rng, dependent);
    for (const std::vector<int>* test : {&imu, &gnss}) {
      const SubspaceSlope s = subspaceSlope(fa, basis, *test);
      const Dense d = denseOf(*w, basis, *test);
      EXPECT_LT((s.noncentrality - d.D).norm(), 1e-8 * (1 + d.D.norm()));
      EXPECT_LT((s.effects - d.KU).norm(), 1e-9 * (1 + d.KU.norm()));
      for (int q = 0; q < 3; ++q) {
        ASSERT_TRUE(std::isfinite(s.slope[q]));
        auto ratio = [&](const Eigen::VectorXd& c) {
          const double e = d.KU.row(q).dot(c);
          return std::abs(e) / std::sqrt(c.dot(d.D * c));
        };
        double sampled = 0;
        for (int t = 0; t < 20000; ++t) {
          const Eigen::VectorXd c = Eigen::VectorXd::NullaryExpr(d.U.cols(), [&] { return n01(rng); });
          sampled = std::max(sampled, ratio(c));
        }
        // Every basis direction alone too.
        for (Eigen::Index j = 0; j < d.U.cols(); ++j) sampled = std::max(sampled, ratio(Eigen::VectorXd::Unit(d.U.cols(), j)));
        EXPECT_GE(s.slope[q], sampled * (1 - 1e-9)) << "axis " << q;
        // Attained by its argmax, and the search comes close (4 dimensions, 20000 samples).
        EXPECT_NEAR(ratio(s.argmax[static_cast<std::size_t>(q)]), s.slope[q], 1e-7 * s.slope[q]) << "axis " << q;
        EXPECT_GT(sampled, 0.9 * s.slope[q]) << "axis " << q;
      }
    }
  }
}

TEST(FaultSubspace, UndetectableDirectionThatMovesThePositionIsInfinite) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 29);
  FusedAnalysis fa(*w->marginals, w->G);
  std::mt19937 rng(9);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  const std::vector<FaultDirection> basis = randomBasis(imu, 2, rng, false);
  // Tested by no row: d = 0 for every direction that moves the position.
  const SubspaceSlope s = subspaceSlope(fa, basis, {});
  for (int q = 0; q < 3; ++q) EXPECT_TRUE(std::isinf(s.slope[q]));
  // The empty subspace moves nothing.
  const SubspaceSlope none = subspaceSlope(fa, {}, imu);
  EXPECT_EQ(none.slope, Eigen::Vector3d::Zero());
}

// In the monitor: a block whose faults are a subspace gets a max slope at least that of any fixed
// directions inside it (the basis, their sum), the way the IMU steps were taken one by one.
TEST(FaultSubspace, MonitorTakesTheWorstDirectionOfTheSubspace) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  std::mt19937 rng(3);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  const std::vector<FaultDirection> basis = randomBasis(imu, 3, rng, false);
  std::vector<FaultDirection> fixed = basis;
  fixed.push_back(combineFaults(basis, Eigen::Vector3d::Ones()));
  auto [alloc, specs] = imgiv::integrity::testing::toyMonitor(fa);
  specs[1].single_row_faults = false;
  specs[1].extra_faults = fixed;
  const EpochIntegrity by_direction = evaluateFused(fa, specs, alloc, 6.0);
  specs[1].extra_faults.clear();
  specs[1].fault_subspaces = {basis};
  const EpochIntegrity by_subspace = evaluateFused(fa, specs, alloc, 6.0);
  const Dense d = denseOf(*w, basis, imu);
  for (int q = 0; q < 3; ++q) {
    EXPECT_GE(by_subspace.terms[1].max_slope[q], by_direction.terms[1].max_slope[q] * (1 - 1e-9)) << q;
    // Dense: √(k_qᵀ D⁻¹ k_q).
    const Eigen::VectorXd k = d.KU.row(q).transpose();
    EXPECT_NEAR(by_subspace.terms[1].max_slope[q], std::sqrt(k.dot(d.D.ldlt().solve(k))), 1e-7 * by_subspace.terms[1].max_slope[q]);
  }
  EXPECT_GE(by_subspace.levels.hpeb, by_direction.levels.hpeb * (1 - 1e-12));
}

// The monitor's reported worst direction (EpochIntegrity::worst_faults) over several subspaces,
// shaped as the estimator's IMU step subspaces (six directions over the intervals from a start
// on): pushed through dense algebra it attains the block's horizontal max slope, and no random
// direction of any subspace does better.
TEST(FaultSubspace, ReportedWorstDirectionAttainsTheSlopeAndBeatsRandomOnes) {
  auto w = imgiv::integrity::testing::makeToyWindow(6, 4, 37);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> imu = fa.rowsOf(SensorBlock::kImu);
  ASSERT_EQ(imu.size(), 30u);  // 5 intervals of 6 rows
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  std::vector<std::vector<FaultDirection>> subspaces;
  for (std::size_t start = 0; start < 4; ++start)
    subspaces.push_back(randomBasis(std::vector<int>(imu.begin() + 6 * static_cast<long>(start), imu.end()), 6, rng, false));
  auto [alloc, specs] = imgiv::integrity::testing::toyMonitor(fa);
  specs[1].single_row_faults = false;
  specs[1].fault_subspaces = subspaces;
  const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 6.0);
  ASSERT_EQ(ei.worst_faults.size(), 3u);
  EXPECT_EQ(ei.worst_faults[0].subspace, -1);  // no subspace in the GNSS block
  const WorstFault& worst = ei.worst_faults[1];
  ASSERT_GE(worst.subspace, 0);
  ASSERT_TRUE(worst.axis == 0 || worst.axis == 1);
  EXPECT_NEAR(worst.coefficients.norm(), 1.0, 1e-12);
  const double horizontal = std::max(ei.terms[1].max_slope[0], ei.terms[1].max_slope[1]);
  EXPECT_NEAR(worst.slope, horizontal, 1e-12 * horizontal);
  auto ratio = [&](const Dense& d, int q, const Eigen::VectorXd& c) {
    return std::abs(d.KU.row(q).dot(c)) / std::sqrt(c.dot(d.D * c));
  };
  const Dense dw = denseOf(*w, subspaces[static_cast<std::size_t>(worst.subspace)], imu);
  EXPECT_NEAR(ratio(dw, worst.axis, worst.coefficients), worst.slope, 1e-7 * worst.slope);
  double sampled = 0.0;
  for (const auto& basis : subspaces) {
    const Dense d = denseOf(*w, basis, imu);
    for (int t = 0; t < 5000; ++t) {
      const Eigen::VectorXd c = Eigen::VectorXd::NullaryExpr(6, [&] { return n01(rng); });
      for (int q = 0; q < 2; ++q) sampled = std::max(sampled, ratio(d, q, c));
    }
  }
  EXPECT_GE(worst.slope, sampled * (1 - 1e-9));
  // Each subspace's own worst (EpochIntegrity::subspace_worst_faults) attains its dense slope
  // √(k_qᵀ D⁻¹ k_q), and the overall worst is the largest of them.
  ASSERT_EQ(ei.subspace_worst_faults.size(), 3u);
  ASSERT_EQ(ei.subspace_worst_faults[1].size(), subspaces.size());
  double largest = 0.0;
  for (std::size_t j = 0; j < subspaces.size(); ++j) {
    const WorstFault& own = ei.subspace_worst_faults[1][j];
    ASSERT_EQ(own.subspace, static_cast<int>(j));
    const Dense d = denseOf(*w, subspaces[j], imu);
    const Eigen::VectorXd k = d.KU.row(own.axis).transpose();
    EXPECT_NEAR(own.slope, std::sqrt(k.dot(d.D.ldlt().solve(k))), 1e-7 * own.slope) << j;
    EXPECT_NEAR(ratio(d, own.axis, own.coefficients), own.slope, 1e-7 * own.slope) << j;
    largest = std::max(largest, own.slope);
  }
  EXPECT_EQ(largest, worst.slope);
  EXPECT_GT(sampled, 0.5 * worst.slope);  // the search is in the right range
  EXPECT_EQ(ei.worst_faults[2].subspace, -1);  // nor in the vision block
}

// Two satellites at once (worstPairSlope): the max over the pairs of the dense k_abᵀ D_ab⁻¹ k_ab,
// at least every sampled ratio of random combinations of the worst pair and the worst single
// satellite's slope; and the monitor's pair term uses it only when the pairs are monitored.
TEST(FaultSubspace, WorstPairOfSatellitesMatchesDense) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 13, 3.0, true);
  FusedAnalysis fa(*w->marginals, w->G);
  const std::vector<int> gnss = fa.rowsOf(SensorBlock::kGnss);
  std::map<int, std::vector<int>> by_sat;
  for (int r : gnss)
    if (w->system->rowInfo()[static_cast<std::size_t>(r)].id >= 0) by_sat[w->system->rowInfo()[static_cast<std::size_t>(r)].id].push_back(r);
  std::vector<FaultDirection> sats;
  for (const auto& [id, rows] : by_sat) sats.push_back(constantBiasFault(*w->system, rows));
  ASSERT_GE(sats.size(), 4u);
  const Eigen::Vector3d pair = worstPairSlope(fa, sats, gnss);
  const Dense d = denseOf(*w, sats, gnss);
  const Eigen::Vector3d single = maxSlope(fa.slopes(sats, gnss));
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  for (int q = 0; q < 3; ++q) {
    double dense = 0.0;
    Eigen::Index wa = 0, wb = 1;
    for (Eigen::Index a = 0; a < d.D.rows(); ++a)
      for (Eigen::Index b = a + 1; b < d.D.rows(); ++b) {
        const Eigen::Vector2d k(d.KU(q, a), d.KU(q, b));
        Eigen::Matrix2d D;
        D << d.D(a, a), d.D(a, b), d.D(b, a), d.D(b, b);
        const double s = std::sqrt(k.dot(D.ldlt().solve(k)));
        if (s > dense) { dense = s; wa = a; wb = b; }
      }
    EXPECT_NEAR(pair[q], dense, 1e-6 * dense) << "axis " << q;
    EXPECT_GE(pair[q], single[q] * (1 - 1e-9)) << "axis " << q;
    double sampled = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector2d c(n01(rng), n01(rng));
      const double num = std::abs(d.KU(q, wa) * c[0] + d.KU(q, wb) * c[1]);
      const double den = std::sqrt(c[0] * c[0] * d.D(wa, wa) + 2 * c[0] * c[1] * d.D(wa, wb) + c[1] * c[1] * d.D(wb, wb));
      sampled = std::max(sampled, num / den);
    }
    EXPECT_GE(pair[q], sampled * (1 - 1e-9)) << "axis " << q;
    EXPECT_GT(sampled, 0.99 * pair[q]) << "axis " << q;
  }
  // The monitor: the GNSS term's pair slope only where the allocation monitors the pairs.
  RiskConfig rc;
  rc.num_satellites = static_cast<int>(sats.size());
  std::vector<BlockSpec> specs;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision})
    specs.push_back({b, fa.rowsOf(b), {}, {}, 1e-5, 1.0});
  specs[0].satellite_faults = sats;
  const EpochIntegrity unmonitored = evaluateFused(fa, specs, allocateRisk(rc), 6.0);
  EXPECT_EQ(unmonitored.terms[0].pair_slope, Eigen::Vector3d::Zero());
  rc.p_satellite = 1e-3;  // P(≥ 2 of 6) ≈ 1.5e-5 > P_THRES 8e-8
  const RiskAllocation monitored_alloc = allocateRisk(rc);
  ASSERT_TRUE(monitored_alloc.pairs.allocated);
  const EpochIntegrity monitored = evaluateFused(fa, specs, monitored_alloc, 6.0);
  EXPECT_EQ(monitored.terms[0].pair_slope, pair);
  bool has_gg = false;
  for (const ModeProtection& m : monitored.levels.modes)
    if (m.mode.name() == "GG") {
      has_gg = true;
      double lambda = -1.0;  // the GNSS test's λ_a at the pair mode's horizontal P_MD
      for (const auto& [p_md, terms] : monitored.terms_at_p_md)
        if (p_md == monitored_alloc.pairs.p_md_h) lambda = terms[0].lambda_a;
      ASSERT_GT(lambda, 0.0);
      EXPECT_NEAR(m.fault_term[0], pair[0] * std::sqrt(lambda), 1e-12 * m.fault_term[0]);
      EXPECT_NEAR(m.peb_axes[0], monitored_alloc.pairs.k_md_h * fa.positionSigma()[0] + m.fault_term[0], 1e-9);
    }
  EXPECT_TRUE(has_gg);
}
