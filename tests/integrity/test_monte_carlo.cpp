// Monte Carlo on a linear-Gaussian toy window: the false-alarm rate of the block tests, and
// the calibration of the PEB: with faults of the worst direction at the λ_a magnitude, the
// rate of (HPE > HPEB and not detected) must stay within the allocated P(HMI | F_i)
// (Clopper–Pearson bounds, Boost).
#include <cmath>
#include <iostream>
#include <random>
#include <string>

#include <boost/math/distributions/binomial.hpp>
#include <gtest/gtest.h>

#include "imgiv/integrity/fault_detection.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/protection_level.h"
#include "imgiv/integrity/risk_allocation.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;
using boost::math::binomial_distribution;

namespace {
double upperBound(int k, int n, double alpha) {
  return binomial_distribution<>::find_upper_bound_on_p(n, k, alpha);
}
double lowerBound(int k, int n, double alpha) {
  return binomial_distribution<>::find_lower_bound_on_p(n, k, alpha);
}
Eigen::VectorXd draw(std::mt19937& rng, int m) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd y(m);
  for (int i = 0; i < m; ++i) y[i] = normal(rng);
  return y;
}
}  // namespace

TEST(MonteCarlo, FalseAlarmRate) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 29);
  FusedAnalysis fa(*w->marginals, w->G);
  const int m = w->system->rows();
  std::vector<int> all(m);
  for (int i = 0; i < m; ++i) all[i] = i;
  const std::vector<std::pair<const char*, std::vector<int>>> blocks{
      {"all rows", all}, {"GNSS", fa.rowsOf(SensorBlock::kGnss)}, {"IMU", fa.rowsOf(SensorBlock::kImu)},
      {"VISION", fa.rowsOf(SensorBlock::kVision)}};
  const double p_fa = 0.05;
  const int n = 4000;
  std::vector<int> alarms(blocks.size(), 0);
  std::mt19937 rng(1234);
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd e = fa.postFitResiduals(draw(rng, m));
    for (std::size_t b = 0; b < blocks.size(); ++b)
      alarms[b] += testBlock(SensorBlock::kOther, blocks[b].second, e, fa.redundancies(), p_fa).failed;
  }
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const BlockTest t = testBlock(SensorBlock::kOther, blocks[b].second, fa.residuals(), fa.redundancies(), p_fa);
    std::cout << "[false alarms] " << blocks[b].first << ": dof " << t.dof << " (Σr " << t.redundancy << "), "
              << alarms[b] << " / " << n << " = " << double(alarms[b]) / n << " for P_FA " << p_fa << "\n";
    // Never above P_FA (99.9 % Clopper–Pearson).
    EXPECT_LE(lowerBound(alarms[b], n, 0.0005), p_fa) << blocks[b].first;
    // P_FA inside the interval where the statistic is (nearly) a χ²: the whole system (exact,
    // S̃ a projector) and the blocks of many redundant rows. The IMU block's redundancy (Σr ≈ 3.8)
    // is spread over rows of small r_m: its statistic Σ λ_i χ²(1), λ_i < 1, has a lighter tail
    // than χ²(round Σr), so its false-alarm rate is below P_FA (conservative, see
    // docs/integrity.md).
    if (std::string(blocks[b].first) != "IMU") {
      EXPECT_GE(upperBound(alarms[b], n, 0.0005), p_fa) << blocks[b].first;
    }
  }
}

TEST(MonteCarlo, PebBoundsInjectedWorstCaseFaults) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 31);
  FusedAnalysis fa(*w->marginals, w->G);
  const int m = w->system->rows();
  // A testable risk: large priors and P_HMI, so that P(HMI | F_i) can be counted.
  RiskConfig rc;
  rc.p_hmi = 0.02;
  rc.p_satellite = 0.01;
  rc.p_imu = 0.01;
  rc.p_vision = 0.01;
  rc.unallocated_budget = 1e-3;
  const RiskAllocation alloc = allocateRisk(rc);
  ASSERT_EQ(alloc.allocatedCount(), 4);  // none, G, I, V
  const double p_fa = 0.01, p_md = 0.1;
  const SensorBlock blocks[3] = {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision};
  std::vector<std::vector<int>> rows;
  std::vector<SensorFaultTerm> terms;
  std::vector<std::vector<FaultSlope>> slopes;
  std::vector<BlockTest> tests;
  for (SensorBlock b : blocks) {
    rows.push_back(fa.rowsOf(b));
    tests.push_back(testBlock(b, rows.back(), fa.residuals(), fa.redundancies(), p_fa));
    slopes.push_back(fa.rowSlopes(rows.back(), rows.back()));
    terms.push_back({b, maxSlope(slopes.back()), minimumDetectableNonCentrality(tests.back(), p_md), {}});
  }
  const ProtectionLevels pl = computeProtectionLevels(alloc, fa.positionSigma(), terms, 1e9);
  auto modeHpeb = [&](std::uint8_t faulty) {
    for (const auto& mp : pl.modes)
      if (mp.mode.faulty == faulty) return mp.hpeb;
    ADD_FAILURE() << "mode not allocated";
    return 0.0;
  };
  const int n = 20000;
  std::mt19937 rng(4321);
  std::uniform_int_distribution<int> coin(0, 1);
  // Fault-free mode: HPE > HPEB_none.
  {
    int bad = 0;
    const double hpeb = modeHpeb(0);
    for (int t = 0; t < n; ++t) {
      const Eigen::Vector3d err = fa.positionChange(draw(rng, m));
      bad += std::hypot(err[0], err[1]) > hpeb;
    }
    const double ub = upperBound(bad, n, 0.05);
    std::cout << "[calibration] none: HPEB " << hpeb << " m, HPE > HPEB " << bad << " / " << n << ", 95 % bound " << ub
              << " vs P(HMI|F) " << alloc.modes[0].p_hmi_given_h << "\n";
    EXPECT_LE(ub, alloc.modes[0].p_hmi_given_h);
  }
  // Single-sensor modes: fault on the worst row (largest horizontal slope) at √λ_a / √d_m
  // whitened, so that its non-centrality in the block statistic is λ_a; also at ½ and 1½ times.
  const std::uint8_t bits[3] = {FaultMode::kGnss, FaultMode::kImu, FaultMode::kVision};
  for (int s = 0; s < 3; ++s) {
    int worst = 0;
    for (std::size_t j = 0; j < slopes[s].size(); ++j)
      if (std::hypot(slopes[s][j].slope[0], slopes[s][j].slope[1]) >
          std::hypot(slopes[s][worst].slope[0], slopes[s][worst].slope[1]))
        worst = static_cast<int>(j);
    const int row = rows[s][worst];
    const double hpeb = modeHpeb(bits[s]);
    const double allowed = alloc.modes[bits[s]].p_hmi_given_h;
    for (double scale : {0.5, 1.0, 1.5}) {
      const double a = scale * std::sqrt(terms[s].lambda_a / slopes[s][worst].noncentrality);
      int hmi = 0, missed = 0;
      for (int t = 0; t < n; ++t) {
        Eigen::VectorXd y = draw(rng, m);
        y[row] += coin(rng) ? a : -a;
        const Eigen::VectorXd e = fa.postFitResiduals(y);
        const bool detected = testBlock(blocks[s], rows[s], e, fa.redundancies(), p_fa).failed;
        const Eigen::Vector3d err = fa.positionChange(y);
        missed += !detected;
        hmi += !detected && std::hypot(err[0], err[1]) > hpeb;
      }
      const double ub = upperBound(hmi, n, 0.05);
      std::cout << "[calibration] " << FaultMode{bits[s]}.name() << " x" << scale << " √λ_a (λ_a " << terms[s].lambda_a
                << ", dof " << tests[s].dof << "): HPEB " << hpeb << " m, missed " << double(missed) / n
                << (scale == 1.0 ? " (P_MD 0.1)" : "") << ", HMI " << hmi << " / " << n << ", 95 % bound " << ub
                << " vs P(HMI|F) " << allowed << "\n";
      EXPECT_LE(ub, allowed) << FaultMode{bits[s]}.name() << " " << scale;
    }
  }
}

TEST(MonteCarlo, PebBoundsSatelliteBiasOverTheWindow) {
  // A satellite's constant pseudorange bias over the window (the simulator's fault), as a
  // multi-row fault direction: the worst satellite at √λ_a, with the PEB of evaluateFused
  // built with every satellite's direction among the GNSS faults.
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 47);
  FusedAnalysis fa(*w->marginals, w->G);
  const int m = w->system->rows();
  RiskConfig rc;
  rc.p_hmi = 0.02;
  rc.p_satellite = 0.01;
  rc.p_imu = 0.01;
  rc.p_vision = 0.01;
  rc.unallocated_budget = 1e-3;
  const RiskAllocation alloc = allocateRisk(rc);
  std::vector<BlockSpec> specs;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision})
    specs.push_back({b, fa.rowsOf(b), {}, {}, 0.01, 0.1});
  for (int id = 100; id < 106; ++id) {
    std::vector<int> rows;
    for (int r : specs[0].test_rows)
      if (w->system->rowInfo()[r].id == id && w->system->rowInfo()[r].sigma > 1.0) rows.push_back(r);
    specs[0].extra_faults.push_back(constantBiasFault(*w->system, rows));
  }
  const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 1e9);
  const auto sat_slopes = fa.slopes(specs[0].extra_faults, specs[0].test_rows);
  int worst = 0;
  for (int j = 1; j < 6; ++j)
    if (std::hypot(sat_slopes[j].slope[0], sat_slopes[j].slope[1]) >
        std::hypot(sat_slopes[worst].slope[0], sat_slopes[worst].slope[1]))
      worst = j;
  double hpeb = 0;
  for (const auto& mp : ei.levels.modes)
    if (mp.mode.faulty == FaultMode::kGnss) hpeb = mp.hpeb;
  ASSERT_GT(hpeb, 0.0);
  const double allowed = alloc.modes[FaultMode::kGnss].p_hmi_given_h;
  const FaultDirection& f = specs[0].extra_faults[worst];
  const double lambda_a = ei.terms[0].lambda_a;
  std::mt19937 rng(777);
  std::uniform_int_distribution<int> coin(0, 1);
  const int n = 20000;
  for (double scale : {0.5, 1.0, 1.5}) {
    const double a = scale * std::sqrt(lambda_a / sat_slopes[worst].noncentrality);
    int hmi = 0, missed = 0;
    for (int t = 0; t < n; ++t) {
      Eigen::VectorXd y = draw(rng, m);
      const double sgn = coin(rng) ? a : -a;
      for (std::size_t i = 0; i < f.rows.size(); ++i) y[f.rows[i]] += sgn * f.values[static_cast<Eigen::Index>(i)];
      const Eigen::VectorXd e = fa.postFitResiduals(y);
      const bool detected = testBlock(SensorBlock::kGnss, specs[0].test_rows, e, fa.redundancies(), 0.01).failed;
      const Eigen::Vector3d err = fa.positionChange(y);
      missed += !detected;
      hmi += !detected && std::hypot(err[0], err[1]) > hpeb;
    }
    const double ub = upperBound(hmi, n, 0.05);
    std::cout << "[calibration] satellite " << 100 + worst << " bias over the window x" << scale << " √λ_a (λ_a "
              << lambda_a << ", dof " << ei.tests[0].dof << "): HPEB_G " << hpeb << " m, missed " << double(missed) / n
              << ", HMI " << hmi << " / " << n << ", 95 % bound " << ub << " vs P(HMI|G) " << allowed << "\n";
    EXPECT_LE(ub, allowed) << scale;
  }
}
