// The fused quantities (P, K, h, r, e, d_m, slopes, multi-row faults), block tests, exclusion
// and PEB against dense linear algebra on a small window.
#include <cmath>
#include <limits>
#include <iostream>
#include <random>
#include <tuple>

#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <gtest/gtest.h>

#include "imgiv/integrity/exclusion.h"
#include "imgiv/integrity/fault_detection.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/protection_level.h"
#include "imgiv/core/chi_square.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;
using imgiv::integrity::testing::makeToyWindow;

namespace {
std::vector<int> denseRowsOf(const SparseLinearSystem& sys, SensorBlock block) {
  std::vector<int> rows;
  for (int i = 0; i < sys.rows(); ++i)
    if (sys.rowInfo()[i].block == block) rows.push_back(i);
  return rows;
}
}  // namespace

TEST(FusedAnalysis, QuantitiesMatchDense) {
  auto w = makeToyWindow(5, 4, 7);
  ASSERT_LE(w->system->dimension(), 60);
  FusedAnalysis fa(*w->marginals, w->G);
  const Eigen::Matrix3d P = w->G * w->Hinv * w->G.transpose();
  EXPECT_LT((fa.positionCovariance() - P).norm(), 1e-9 * P.norm());
  const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
  EXPECT_LT((fa.hatRows() - K).norm(), 1e-9 * K.norm());
  const Eigen::VectorXd h = (w->A * w->Hinv * w->A.transpose()).diagonal();
  EXPECT_LT((fa.leverages() - h).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((fa.redundancies() - (Eigen::VectorXd::Ones(h.size()) - h)).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::VectorXd e = w->S * w->b;
  EXPECT_LT((fa.residuals() - e).norm(), 1e-9 * e.norm());
  // Total redundancy m − n.
  EXPECT_NEAR(fa.redundancies().sum(), w->system->rows() - w->system->dimension(), 1e-8);
}

TEST(FusedAnalysis, SlopesWithBlockNonCentrality) {
  auto w = makeToyWindow(5, 4, 11);
  FusedAnalysis fa(*w->marginals, w->G);
  const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
  for (SensorBlock block : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
    const auto rows = fa.rowsOf(block);
    ASSERT_EQ(rows, denseRowsOf(*w->system, block));
    const auto slopes = fa.rowSlopes(rows, rows);
    for (std::size_t j = 0; j < rows.size(); ++j) {
      const int m = rows[j];
      double d = 0;  // d_m = Σ_{i in block} S̃_im²
      for (int i : rows) d += w->S(i, m) * w->S(i, m);
      EXPECT_NEAR(slopes[j].noncentrality, d, 1e-9);
      EXPECT_LE(d, w->S(m, m) + 1e-12);  // d_m ≤ r_m
      for (int q = 0; q < 3; ++q) {
        // Unwhitened |K_qm| σ_m / √d_m.
        const double Kunw = K(q, m) / w->system->rowInfo()[m].sigma;
        EXPECT_NEAR(slopes[j].slope[q], std::abs(Kunw) * w->system->rowInfo()[m].sigma / std::sqrt(d),
                    1e-8 * (1 + slopes[j].slope[q]));
      }
    }
  }
  // When the block is the whole system, d_m = r_m.
  std::vector<int> all(w->system->rows());
  for (int i = 0; i < w->system->rows(); ++i) all[i] = i;
  const auto s_all = fa.rowSlopes({3, 40}, all);
  EXPECT_NEAR(s_all[0].noncentrality, w->S(3, 3), 1e-9);
  EXPECT_NEAR(s_all[1].noncentrality, w->S(40, 40), 1e-9);
}

TEST(FusedAnalysis, SlopeBoundsAreConservative) {
  auto w = makeToyWindow(5, 4, 43);
  FusedAnalysis fa(*w->marginals, w->G);
  for (SensorBlock block : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
    const auto rows = fa.rowsOf(block);
    const auto exact = fa.rowSlopes(rows, rows);
    const auto bound = fa.rowSlopeBounds(rows);
    for (std::size_t j = 0; j < rows.size(); ++j) {
      const double r = w->S(rows[j], rows[j]);
      EXPECT_NEAR(bound[j].noncentrality, r * r, 1e-9);
      for (int q = 0; q < 3; ++q) EXPECT_GE(bound[j].slope[q], exact[j].slope[q] * (1 - 1e-9));
    }
  }
}

TEST(FusedAnalysis, MultiRowFaultDirections) {
  auto w = makeToyWindow(5, 4, 13);
  FusedAnalysis fa(*w->marginals, w->G);
  const auto gnss = fa.rowsOf(SensorBlock::kGnss);
  // Satellite 102 over the window, a constant pseudorange bias.
  std::vector<int> sat;
  for (int r : gnss)
    if (w->system->rowInfo()[r].id == 102 && w->system->rowInfo()[r].sigma > 1.0) sat.push_back(r);  // pseudoranges
  ASSERT_EQ(static_cast<int>(sat.size()), 5);
  // An IMU bias step: the position rows of intervals 2 and 3.
  const auto imu = fa.rowsOf(SensorBlock::kImu, [](int, const RowInfo& i) { return i.id >= 2; });
  FaultDirection step;
  for (int r : imu) step.rows.push_back(r);
  step.values = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>(step.rows.size()), 1.0, 2.0);
  const std::vector<FaultDirection> faults{constantBiasFault(*w->system, sat), step};
  const auto s = fa.slopes(faults, gnss);
  const auto s_imu = fa.slopes({step}, fa.rowsOf(SensorBlock::kImu));
  const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
  auto dense = [&](const FaultDirection& f, const std::vector<int>& test_rows, Eigen::Vector3d& effect) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(w->A.rows());
    for (std::size_t i = 0; i < f.rows.size(); ++i) u[f.rows[i]] = f.values[static_cast<Eigen::Index>(i)];
    effect = K * u;
    const Eigen::VectorXd su = w->S * u;
    double d = 0;
    for (int r : test_rows) d += su[r] * su[r];
    return d;
  };
  Eigen::Vector3d effect;
  double d = dense(faults[0], gnss, effect);
  EXPECT_NEAR(s[0].noncentrality, d, 1e-9 * d);
  EXPECT_LT((s[0].position_effect - effect).norm(), 1e-9 * effect.norm());
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(s[0].slope[q], std::abs(effect[q]) / std::sqrt(d), 1e-8);
  d = dense(step, gnss, effect);
  EXPECT_NEAR(s[1].noncentrality, d, 1e-9 * (d + 1e-9));
  d = dense(step, fa.rowsOf(SensorBlock::kImu), effect);
  EXPECT_NEAR(s_imu[0].noncentrality, d, 1e-9 * d);
  EXPECT_LT((s_imu[0].position_effect - effect).norm(), 1e-9 * effect.norm());
}

TEST(FaultDetection, BlockTestAndExclusionMatchDense) {
  auto w = makeToyWindow(5, 4, 17);
  FusedAnalysis fa(*w->marginals, w->G);
  const Eigen::VectorXd e = w->S * w->b;
  const auto gnss = fa.rowsOf(SensorBlock::kGnss);
  // Last two epochs only: the satellites' rows of epochs 3, 4.
  const auto last = fa.rowsOf(SensorBlock::kGnss, [&](int row, const RowInfo&) { return row >= gnss[36]; });
  ASSERT_EQ(last.size(), 24u);
  for (const auto& rows : {gnss, last}) {
    const BlockTest t = testBlock(SensorBlock::kGnss, rows, fa.residuals(), fa.redundancies(), 1e-3);
    double stat = 0, red = 0;
    for (int r : rows) {
      stat += e[r] * e[r];
      red += w->S(r, r);
    }
    EXPECT_NEAR(t.statistic, stat, 1e-9 * stat);
    EXPECT_NEAR(t.redundancy, red, 1e-9);
    EXPECT_EQ(t.dof, static_cast<int>(std::lround(red)));
    EXPECT_DOUBLE_EQ(t.threshold, chiSquareThreshold(1e-3, t.dof));
    EXPECT_EQ(t.failed, stat > t.threshold);
  }
  // Exclusion: a 40σ bias on one row of satellite 104 is the largest normalized residual.
  Eigen::VectorXd y = Eigen::VectorXd::Zero(w->A.rows());
  const int bad = gnss[4 * 12 + 2 * 4];
  ASSERT_EQ(w->system->rowInfo()[bad].id, 104);
  y[bad] = 40.0;
  const Eigen::VectorXd ey = fa.postFitResiduals(w->b + y);
  EXPECT_LT((ey - w->S * (w->b + y)).norm(), 1e-9 * ey.norm());
  const BlockTest t = testBlock(SensorBlock::kGnss, gnss, ey, fa.redundancies(), 1e-3);
  EXPECT_TRUE(t.failed);
  const ExclusionCandidate c = largestNormalizedResidual(gnss, ey, fa.redundancies(), w->system->rowInfo());
  int best = -1;
  double wbest = -1;
  for (int r : gnss) {
    const double wr = std::abs(ey[r]) / std::sqrt(w->S(r, r));
    if (wr > wbest) { wbest = wr; best = r; }
  }
  EXPECT_EQ(c.row, best);
  EXPECT_EQ(c.row, bad);
  EXPECT_NEAR(c.normalized_residual, wbest, 1e-9 * wbest);
  EXPECT_EQ(c.id, 104);
  EXPECT_EQ(c.group.size(), 10u);
}

TEST(Exclusion, GroupWTestMatchesDense) {
  auto w = makeToyWindow(5, 4, 41);
  FusedAnalysis fa(*w->marginals, w->G);
  std::vector<FaultDirection> sats;
  for (int id = 100; id < 106; ++id) {
    std::vector<int> rows;
    for (int r : fa.rowsOf(SensorBlock::kGnss))
      if (w->system->rowInfo()[r].id == id && w->system->rowInfo()[r].sigma > 1.0) rows.push_back(r);
    sats.push_back(constantBiasFault(*w->system, rows));
  }
  const auto ws = groupWTests(fa, sats);
  const Eigen::VectorXd e = w->S * w->b;
  for (std::size_t j = 0; j < sats.size(); ++j) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(w->A.rows());
    for (std::size_t i = 0; i < sats[j].rows.size(); ++i) u[sats[j].rows[i]] = sats[j].values[static_cast<Eigen::Index>(i)];
    const double ref = std::abs(u.dot(e)) / std::sqrt(u.dot(w->S * u));
    EXPECT_NEAR(ws[j], ref, 1e-9 * (1 + ref));
  }
}

TEST(ProtectionLevel, PerModeFormula) {
  auto w = makeToyWindow(5, 4, 19);
  FusedAnalysis fa(*w->marginals, w->G);
  RiskConfig rc;
  rc.num_satellites = 6;
  const RiskAllocation alloc = allocateRisk(rc);
  // λ_a of each block at a mode's own P_MD (capped by the specs' 1e-3 below), solved here by
  // bisection on Boost's non-central χ² CDF.
  std::vector<BlockTest> block_tests;
  std::vector<Eigen::Vector3d> block_slopes;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
    const auto rows = fa.rowsOf(b);
    block_tests.push_back(testBlock(b, rows, fa.residuals(), fa.redundancies(), 1e-5));
    block_slopes.push_back(maxSlope(fa.rowSlopes(rows, rows)));
  }
  auto lambdaAt = [&](int t, double p_md) {
    const BlockTest& bt = block_tests[static_cast<std::size_t>(t)];
    double lo = 0, hi = 1;
    while (boost::math::cdf(boost::math::non_central_chi_squared(bt.dof, hi), bt.threshold) > p_md) hi *= 2;
    for (int it = 0; it < 200 && hi - lo > 1e-10 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (boost::math::cdf(boost::math::non_central_chi_squared(bt.dof, mid), bt.threshold) > p_md ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  std::vector<SensorFaultTerm> terms;
  for (int t = 0; t < 3; ++t)
    terms.push_back({block_tests[static_cast<std::size_t>(t)].block, block_slopes[static_cast<std::size_t>(t)],
                     minimumDetectableNonCentrality(block_tests[static_cast<std::size_t>(t)], 1e-3), {}});
  const Eigen::Vector3d xi = fa.positionSigma();
  const ProtectionLevels pl = computeProtectionLevels(alloc, xi, terms, 6.0);  // one P_MD for all
  ASSERT_EQ(static_cast<int>(pl.modes.size()), alloc.allocatedCount());
  std::vector<BlockSpec> specs;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision})
    specs.push_back({b, fa.rowsOf(b), {}, {}, 1e-5, 1e-3});
  const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 6.0);
  ASSERT_EQ(ei.levels.modes.size(), pl.modes.size());
  double hmax = 0, vmax = 0;
  for (std::size_t i = 0; i < ei.levels.modes.size(); ++i) {
    const ModeProtection& m = ei.levels.modes[i];
    const ModeAllocation& a = alloc.modes[m.mode.faulty];
    // Each mode at min(its P_MD, 1e-3); never below the bound with 1e-3 for all.
    const double p_md = std::min(a.p_md_h, 1e-3);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int t = 0; t < 3; ++t)
      if (m.mode.faulty & (1 << t)) f += block_slopes[static_cast<std::size_t>(t)] * std::sqrt(lambdaAt(t, p_md));
    EXPECT_GE(m.hpeb, pl.modes[i].hpeb * (1 - 1e-12));
    const double e = a.k_md_h * xi[0] + f[0], n = a.k_md_h * xi[1] + f[1];
    EXPECT_NEAR(m.hpeb, std::sqrt(e * e + n * n), 1e-7 * m.hpeb);
    EXPECT_NEAR(m.vpeb, a.k_md_v * xi[2] + f[2], 1e-7 * m.vpeb);
    hmax = std::max(hmax, m.hpeb);
    vmax = std::max(vmax, m.vpeb);
  }
  EXPECT_DOUBLE_EQ(ei.levels.hpeb, hmax);
  EXPECT_DOUBLE_EQ(ei.levels.vpeb, vmax);
  EXPECT_EQ(ei.levels.available, ei.levels.hpeb < 6.0);
  EXPECT_GT(ei.levels.hpeb, 0.0);
  ASSERT_EQ(ei.tests.size(), 3u);
  // A multi-row fault with a larger slope raises its sensor's term: satellite 101's
  // pseudoranges over the window.
  std::vector<int> sat;
  for (int r : specs[0].test_rows)
    if (w->system->rowInfo()[r].id == 101 && w->system->rowInfo()[r].sigma > 1.0) sat.push_back(r);
  specs[0].extra_faults = {constantBiasFault(*w->system, sat)};
  const EpochIntegrity ei2 = evaluateFused(fa, specs, alloc, 6.0);
  const Eigen::Vector3d sat_slope = fa.slopes(specs[0].extra_faults, specs[0].test_rows)[0].slope;
  EXPECT_TRUE(ei2.terms[0].max_slope.isApprox(terms[0].max_slope.cwiseMax(sat_slope)));
  EXPECT_GE(ei2.levels.hpeb, ei.levels.hpeb);
  // A mode needing a missing sensor throws.
  EXPECT_THROW(computeProtectionLevels(alloc, xi, {terms[0]}, 6.0), std::invalid_argument);
}

// A fault's non-centrality in every block's statistic (faultEffects) against dense S̃u, and the
// terms of BlockSpec::other_tests_detect against the formula max_u |K u|_q min_t √(λ_a,t / d_u,t)
// over the own test and the tests of the blocks the mode holds fault-free.
TEST(FusedAnalysis, FaultsSeenByOtherBlocksTests) {
  auto w = makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
  const std::vector<SensorBlock> blocks{SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision};
  std::vector<std::vector<int>> tests;
  for (SensorBlock b : blocks) tests.push_back(fa.rowsOf(b));
  // Two IMU steps (position rows of the later intervals, two shapes).
  const auto imu = fa.rowsOf(SensorBlock::kImu, [](int, const RowInfo& i) { return i.id >= 2; });
  std::vector<FaultDirection> steps(2);
  for (int j = 0; j < 2; ++j) {
    steps[j].rows = imu;
    steps[j].values = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>(imu.size()), 1.0, j == 0 ? 2.0 : -1.0);
  }
  const auto effects = fa.faultEffects(steps, tests);
  std::vector<std::vector<double>> d_dense(2, std::vector<double>(3, 0.0));
  std::vector<Eigen::Vector3d> k_dense(2);
  for (int j = 0; j < 2; ++j) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(w->A.rows());
    for (std::size_t i = 0; i < imu.size(); ++i) u[imu[i]] = steps[j].values[static_cast<Eigen::Index>(i)];
    const Eigen::VectorXd su = w->S * u;
    k_dense[j] = K * u;
    for (int t = 0; t < 3; ++t)
      for (int r : tests[t]) d_dense[j][t] += su[r] * su[r];
    EXPECT_LT((effects[j].position_effect - k_dense[j]).norm(), 1e-9 * k_dense[j].norm());
    for (int t = 0; t < 3; ++t) EXPECT_NEAR(effects[j].noncentrality[t], d_dense[j][t], 1e-9 * (1 + d_dense[j][t]));
    EXPECT_GT(d_dense[j][0], 0.0);  // a step of the IMU moves the GNSS residuals too
  }

  RiskConfig rc;
  rc.num_satellites = 6;
  const RiskAllocation alloc = allocateRisk(rc);
  std::vector<BlockSpec> specs;
  for (std::size_t t = 0; t < 3; ++t) specs.push_back({blocks[t], tests[t], {}, {}, 1e-5, 1e-3});
  specs[1].single_row_faults = false;
  specs[1].extra_faults = steps;
  const EpochIntegrity own = evaluateFused(fa, specs, alloc, 6.0);
  specs[1].other_tests_detect = true;
  const EpochIntegrity with = evaluateFused(fa, specs, alloc, 6.0);
  // Without fault-free blocks (mode GIV) the term is the own test's, as before.
  EXPECT_TRUE(with.terms[1].max_slope.isApprox(own.terms[1].max_slope));
  for (const ModeProtection& m : with.levels.modes) {
    if (!m.mode.imu()) continue;
    // The terms at the mode's P_MD (min of its own and the specs' 1e-3).
    const ModeAllocation& am = alloc.modes[m.mode.faulty];
    const std::vector<SensorFaultTerm>* at = nullptr;
    for (const auto& [p, t] : with.terms_at_p_md)
      if (p == am.p_md_h) at = &t;
    ASSERT_NE(at, nullptr);
    const double p_md = std::min(am.p_md_h, 1e-3);
    double lambda[3];
    for (int t = 0; t < 3; ++t) {
      lambda[t] = (*at)[static_cast<std::size_t>(t)].lambda_a;
      if (std::isfinite(lambda[t]) && lambda[t] > 0) {
        EXPECT_NEAR(boost::math::cdf(boost::math::non_central_chi_squared(with.tests[t].dof, lambda[t]), with.tests[t].threshold),
                    p_md, 1e-6 * p_md);
      }
    }
    std::vector<int> usable{1};
    if (!m.mode.gnss()) usable.push_back(0);
    if (!m.mode.vision()) usable.push_back(2);
    Eigen::Vector3d term = Eigen::Vector3d::Zero();
    for (int j = 0; j < 2; ++j) {
      double beta = std::numeric_limits<double>::infinity();
      for (int t : usable) beta = std::min(beta, std::sqrt(lambda[t] / d_dense[j][t]));
      term = term.cwiseMax((k_dense[j].cwiseAbs() * beta).eval());
    }
    Eigen::Vector3d f = term;
    if (m.mode.gnss()) f += (*at)[0].term();
    if (m.mode.vision()) f += (*at)[2].term();
    const ModeAllocation& a = alloc.modes[m.mode.faulty];
    const Eigen::Vector3d xi = fa.positionSigma();
    EXPECT_NEAR(m.hpeb, std::hypot(a.k_md_h * xi[0] + f[0], a.k_md_h * xi[1] + f[1]), 1e-9 * m.hpeb) << m.mode.name();
    // Never above the own-test-only bound of the same mode.
    for (const ModeProtection& o : own.levels.modes)
      if (o.mode == m.mode) {
        EXPECT_LE(m.hpeb, o.hpeb * (1 + 1e-12)) << m.mode.name();
      }
  }
  // An IMU block whose own test has no redundancy (no test rows: dof 0, λ_a = ∞): its steps are
  // bounded only through the other tests.
  specs[1].test_rows.clear();
  const EpochIntegrity blind = evaluateFused(fa, specs, alloc, 6.0);
  specs[1].other_tests_detect = false;
  const EpochIntegrity blind_own = evaluateFused(fa, specs, alloc, 6.0);
  int imu_modes = 0;
  for (std::size_t i = 0; i < blind.levels.modes.size(); ++i) {
    if (blind.levels.modes[i].mode.faulty != FaultMode::kImu) continue;
    ++imu_modes;
    EXPECT_TRUE(std::isfinite(blind.levels.modes[i].hpeb));
    EXPECT_FALSE(std::isfinite(blind_own.levels.modes[i].hpeb));
  }
  EXPECT_EQ(imu_modes, 1);
}

// Many faults at once (several chunks of the interleaved solves, a partial last chunk, rows
// repeated within a fault, faults on rows outside every test) against dense S̃u and K u, and
// maxRowSlope (pruned by the bounds, chunks of rows) against the dense max over every row.
TEST(FusedAnalysis, ManyFaultsInChunksMatchDense) {
  auto w = makeToyWindow(8, 6, 57);
  FusedAnalysis fa(*w->marginals, w->G);
  const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
  const int m = w->system->rows();
  const std::vector<std::vector<int>> tests{fa.rowsOf(SensorBlock::kGnss), fa.rowsOf(SensorBlock::kVision),
                                            fa.rowsOf(SensorBlock::kImu)};
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> row(0, m - 1);
  std::normal_distribution<double> normal;
  std::vector<FaultDirection> faults;
  for (int j = 0; j < 53; ++j) {
    FaultDirection f;
    const int nr = 1 + j % 5;
    for (int i = 0; i < nr; ++i) f.rows.push_back(row(rng));
    if (j % 7 == 3) f.rows.push_back(f.rows.front());  // the same row twice: the values add up
    f.values.resize(static_cast<Eigen::Index>(f.rows.size()));
    for (Eigen::Index i = 0; i < f.values.size(); ++i) f.values[i] = normal(rng);
    faults.push_back(std::move(f));
  }
  const auto effects = fa.faultEffects(faults, tests);
  ASSERT_EQ(effects.size(), faults.size());
  for (std::size_t j = 0; j < faults.size(); ++j) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(m);
    for (std::size_t i = 0; i < faults[j].rows.size(); ++i) u[faults[j].rows[i]] += faults[j].values[static_cast<Eigen::Index>(i)];
    const Eigen::Vector3d ku = K * u;
    const Eigen::VectorXd su = w->S * u;
    EXPECT_LT((effects[j].position_effect - ku).norm(), 1e-9 * (1 + ku.norm())) << "fault " << j;
    for (std::size_t t = 0; t < tests.size(); ++t) {
      double d = 0;
      for (int r : tests[t]) d += su[r] * su[r];
      EXPECT_NEAR(effects[j].noncentrality[t], d, 1e-9 * (1 + d)) << "fault " << j << ", test " << t;
    }
  }
  for (const auto& rows : tests) {
    Eigen::Vector3d dense = Eigen::Vector3d::Zero();
    for (int mr : rows) {
      double d = 0;
      for (int i : rows) d += w->S(i, mr) * w->S(i, mr);
      for (int q = 0; q < 3; ++q) dense[q] = std::max(dense[q], std::abs(K(q, mr)) / std::sqrt(d));
    }
    FusedAnalysis::MaxRowSlopeCounts counts;
    const Eigen::Vector3d pruned = fa.maxRowSlope(rows, rows, &counts);
    const int computed = counts.exact_rows;
    EXPECT_LT((pruned - dense).norm(), 1e-9 * dense.norm());
    EXPECT_GT(computed, 0);
    EXPECT_LE(computed, static_cast<int>(rows.size()));
  }
}

// The within-factor lower bound of a single-row fault's noncentrality lies between r_m² and
// the dense ‖(S̃ e_m)_T‖², and is tighter than r_m² for rows of the many-row (IMU) factors.
TEST(FusedAnalysis, WithinFactorNoncentralityBoundsTheDenseOneFromBelow) {
  auto w = makeToyWindow(8, 6, 57);
  FusedAnalysis fa(*w->marginals, w->G);
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kVision, SensorBlock::kImu}) {
    const std::vector<int> rows = fa.rowsOf(b);
    std::vector<char> is_test(static_cast<std::size_t>(w->system->rows()), 0);
    for (int r : rows) is_test[r] = 1;
    const std::vector<double> lb = fa.withinFactorNoncentrality(rows, is_test);
    ASSERT_EQ(lb.size(), rows.size());
    int tighter = 0;
    for (std::size_t j = 0; j < rows.size(); ++j) {
      const int m = rows[j];
      double d = 0;
      for (int i : rows) d += w->S(i, m) * w->S(i, m);
      const double r2 = fa.redundancies()[m] * fa.redundancies()[m];
      EXPECT_LE(lb[j], d * (1 + 1e-9) + 1e-15) << toString(b) << " row " << m;
      EXPECT_GE(lb[j], r2 * (1 - 1e-9) - 1e-15) << toString(b) << " row " << m;
      tighter += lb[j] > 1.5 * r2;
    }
    if (b == SensorBlock::kImu) {
      EXPECT_GT(tighter, 0);
    }
  }
}

// maxRowSlope against a test of most rows (all but the GNSS block): d_m then comes from the rows
// outside the test (1 − h_m minus them), and rows whose fault stays mostly outside the test
// (GNSS rows of r_m near 1, d_m ≈ r_m − r_m²) are computed again from the test rows. Both
// against the dense max; and the floor max |K_qm| / √r_m never exceeds it.
TEST(FusedAnalysis, MaxRowSlopeFromTheRowsOutsideTheTestMatchesDense) {
  auto w = makeToyWindow(8, 6, 57);
  FusedAnalysis fa(*w->marginals, w->G);
  const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
  const int m = w->system->rows();
  std::vector<int> test, all;
  for (int i = 0; i < m; ++i) {
    all.push_back(i);
    if (w->system->rowInfo()[i].block != SensorBlock::kGnss) test.push_back(i);
  }
  Eigen::Vector3d dense = Eigen::Vector3d::Zero(), floor = Eigen::Vector3d::Zero();
  for (int mr : all) {
    double d = 0;
    for (int i : test) d += w->S(i, mr) * w->S(i, mr);
    const double r = w->S(mr, mr);
    for (int q = 0; q < 3; ++q) {
      // Rows outside the test are fault candidates too (their bound is ∞; computed exactly).
      dense[q] = std::max(dense[q], d > 1e-12 ? std::abs(K(q, mr)) / std::sqrt(d)
                                              : (std::abs(K(q, mr)) > 1e-8 ? std::numeric_limits<double>::infinity() : 0.0));
      if (r >= 1e-3) floor[q] = std::max(floor[q], std::abs(K(q, mr)) / std::sqrt(r));
    }
  }
  ASSERT_TRUE(dense.allFinite());
  FusedAnalysis::MaxRowSlopeCounts counts;
  const Eigen::Vector3d pruned = fa.maxRowSlope(all, test, &counts);
  const int computed = counts.exact_rows, from_others = counts.from_other_rows, again = counts.recomputed;
  EXPECT_LT((pruned - dense).norm(), 1e-9 * dense.norm()) << pruned.transpose() << " vs " << dense.transpose();
  EXPECT_GT(from_others, 0);
  EXPECT_GT(again, 0);
  EXPECT_LE(again, from_others);
  EXPECT_EQ(from_others, computed);
  EXPECT_LT(computed, m);
  for (int q = 0; q < 3; ++q) EXPECT_LE(floor[q], dense[q] * (1 + 1e-9));
  // Rows outside the system are refused, as faults and as test rows.
  EXPECT_THROW(fa.maxRowSlope({m}, test), std::out_of_range);
  EXPECT_THROW(fa.maxRowSlope(all, {-1}), std::out_of_range);
}

// The same-id lower bound (rows of the same satellite / landmark / interval whose Σ pairs lie in
// the pattern of L) against the dense d_m = Σ_{i in T} S̃_im² and against the dense sum over the
// same-id rows: between r_m² and both of them, and tighter than r_m² somewhere for the two-row
// vision factors and the IMU intervals.
TEST(FusedAnalysis, SameIdNoncentralityBoundsTheDenseOneFromBelow) {
  auto w = makeToyWindow(8, 6, 57);
  FusedAnalysis fa(*w->marginals, w->G);
  const auto& info = w->system->rowInfo();
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kVision, SensorBlock::kImu}) {
    const std::vector<int> rows = fa.rowsOf(b);
    std::vector<char> is_test(static_cast<std::size_t>(w->system->rows()), 0);
    for (int r : rows) is_test[static_cast<std::size_t>(r)] = 1;
    const std::vector<double> lb = fa.sameIdNoncentrality(rows, is_test);
    ASSERT_EQ(lb.size(), rows.size());
    int tighter = 0;
    for (std::size_t j = 0; j < rows.size(); ++j) {
      const int m = rows[j];
      double d = 0, same = 0;
      for (int i : rows) {
        d += w->S(i, m) * w->S(i, m);
        if (info[static_cast<std::size_t>(i)].id == info[static_cast<std::size_t>(m)].id) same += w->S(i, m) * w->S(i, m);
      }
      const double r2 = fa.redundancies()[m] * fa.redundancies()[m];
      EXPECT_LE(lb[j], same * (1 + 1e-9) + 1e-15) << toString(b) << " row " << m;
      EXPECT_LE(lb[j], d * (1 + 1e-9) + 1e-15) << toString(b) << " row " << m;
      EXPECT_GE(lb[j], r2 * (1 - 1e-9) - 1e-15) << toString(b) << " row " << m;
      tighter += lb[j] > 1.5 * r2;
    }
    // The toy's satellites have no states of their own, so their rows at other epochs take
    // little of a pseudorange fault; a landmark's other observations and an interval's own rows
    // take much of theirs.
    if (b != SensorBlock::kGnss) {
      EXPECT_GT(tighter, 0) << toString(b);
    }
  }
}

// maxRowSlope after its first chunk tightens the bounds of the rows still above the running max
// by their satellite's or landmark's rows (sameIdNoncentrality) before solving them. Here the
// first 20 rows of a block are fault candidates outside the test (their bound is ∞, so they
// fill the first chunk), and the block's other rows are the test: on toy windows of several
// sizes, some with a bias state per satellite and epoch (as the estimator's multipath), the
// pruned max equals the dense one, and some rows were tightened and then never solved.
TEST(FusedAnalysis, MaxRowSlopeWithSameIdBoundsMatchesDense) {
  int tightened = 0, settled = 0;
  for (auto [epochs, landmarks, seed, biases] : {std::tuple{8, 6, 57u, false}, std::tuple{12, 10, 3u, false},
                                                 std::tuple{12, 4, 3u, true}, std::tuple{20, 6, 11u, true}}) {
    auto w = makeToyWindow(epochs, landmarks, seed, 3.0, biases);
    FusedAnalysis fa(*w->marginals, w->G);
    const Eigen::MatrixXd K = w->G * w->Hinv * w->A.transpose();
    for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kVision}) {
      const std::vector<int> rows = fa.rowsOf(b);
      const std::vector<int> test(rows.begin() + 20, rows.end());
      Eigen::Vector3d dense = Eigen::Vector3d::Zero();
      for (int mr : rows) {
        double d = 0;
        for (int i : test) d += w->S(i, mr) * w->S(i, mr);
        for (int q = 0; q < 3; ++q)
          dense[q] = std::max(dense[q], d > 1e-12 ? std::abs(K(q, mr)) / std::sqrt(d)
                                                  : (std::abs(K(q, mr)) > 1e-8 ? std::numeric_limits<double>::infinity() : 0.0));
      }
      FusedAnalysis::MaxRowSlopeCounts counts;
      const Eigen::Vector3d pruned = fa.maxRowSlope(rows, test, &counts);
      EXPECT_LT((pruned - dense).norm(), 1e-9 * dense.norm()) << toString(b) << " " << epochs;
      EXPECT_LE(counts.settled, counts.tightened);
      std::cout << "[same-id] " << toString(b) << " epochs " << epochs << (biases ? " with biases" : "") << ": rows "
                << rows.size() << ", solved " << counts.exact_rows << ", tightened " << counts.tightened << ", settled "
                << counts.settled << "\n";
      tightened += counts.tightened;
      settled += counts.settled;
    }
  }
  EXPECT_GT(tightened, 0);
  EXPECT_GT(settled, 0);
}

// A monitored mode whose prior is below its share (conditional budget c ≥ 1, P_MD = 1) needs no
// detection: λ_a = 0, no fault term even where a slope is infinite, and the bound is K ξ alone.
TEST(ProtectionLevel, ModeWithConditionalBudgetOneHasNoFaultTerm) {
  auto w = makeToyWindow(5, 4, 19);
  FusedAnalysis fa(*w->marginals, w->G);
  RiskConfig rc;
  rc.num_satellites = 1;
  rc.unallocated_budget = 0.0;  // every mode monitored; GIV's prior 1e-12 is far below its share
  const RiskAllocation alloc = allocateRisk(rc);
  ASSERT_TRUE(alloc.modes[FaultMode::kGnss | FaultMode::kImu | FaultMode::kVision].allocated);
  ASSERT_EQ(alloc.modes[7].p_md_h, 1.0);
  std::vector<BlockSpec> specs;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision})
    specs.push_back({b, fa.rowsOf(b), {}, {}, 1e-5, 1.0});
  specs[1].test_rows.clear();  // the IMU test untestable: its slopes are infinite
  specs[1].fault_rows = fa.rowsOf(SensorBlock::kImu);
  const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 6.0);
  const Eigen::Vector3d xi = fa.positionSigma();
  for (const ModeProtection& m : ei.levels.modes) {
    if (m.mode.faulty != 7) continue;
    EXPECT_NEAR(m.hpeb, alloc.modes[7].k_md_h * std::hypot(xi[0], xi[1]), 1e-12 * m.hpeb);
    EXPECT_TRUE(std::isfinite(m.hpeb));
  }
}
