// The paper variant against a literal dense implementation of eqs. (23)–(29) and (35) in
// unwhitened units (J, W = Σ⁻¹).
#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/paper_mode.h"
#include "imgiv/core/chi_square.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

TEST(PaperMode, MatchesLiteralDenseEquations) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 23);
  const SparseLinearSystem& sys = *w->system;
  const int k = w->epochs - 1;
  const int px = sys.blockOffset(sys.blockIndex(w->states[k]));
  const int pc = sys.blockOffset(sys.blockIndex(w->clocks[k]));
  auto rowsWhere = [&](SensorBlock b, auto pred) {
    std::vector<int> r;
    for (int i = 0; i < sys.rows(); ++i)
      if (sys.rowInfo()[i].block == b && pred(i)) r.push_back(i);
    return r;
  };
  // Rows touching the newest state: take the ones with a nonzero in its columns.
  auto touches = [&](int i) { return w->A.row(i).segment(px, 6).norm() > 0; };
  std::vector<PaperSensorModel> sensors(3);
  sensors[0].block = SensorBlock::kGnss;  // pseudorange (and Doppler) of epoch k on [p, v, δt]
  sensors[0].rows = rowsWhere(SensorBlock::kGnss, touches);
  sensors[0].columns = {px, px + 1, px + 2, px + 3, px + 4, px + 5, pc};
  sensors[0].G = Eigen::MatrixXd::Zero(3, 7);
  sensors[0].G.leftCols(3).setIdentity();
  sensors[1].block = SensorBlock::kImu;  // the last interval on p_k
  sensors[1].rows = rowsWhere(SensorBlock::kImu, [&](int i) { return sys.rowInfo()[i].id >= k - 2; });
  sensors[1].columns = {px, px + 1, px + 2};
  sensors[1].G = Eigen::MatrixXd::Identity(3, 3);
  sensors[2].block = SensorBlock::kVision;  // the features of epoch k on p_k
  sensors[2].rows = rowsWhere(SensorBlock::kVision, touches);
  sensors[2].columns = {px, px + 1, px + 2};
  sensors[2].G = Eigen::MatrixXd::Identity(3, 3);
  ASSERT_EQ(sensors[0].rows.size(), 12u);
  ASSERT_EQ(sensors[2].rows.size(), 8u);

  const PaperModeResult r = paperMode(sys, sensors);
  const PaperModeResult rr = paperMode(sys, sensors, PaperSlope::kResidualRedundancy);

  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const auto& sm = sensors[s];
    const int m = static_cast<int>(sm.rows.size()), c = static_cast<int>(sm.columns.size());
    Eigen::MatrixXd J(m, c);  // unwhitened Jacobian: σ_i times the whitened row
    Eigen::VectorXd sigma(m);
    for (int i = 0; i < m; ++i) {
      sigma[i] = sys.rowInfo()[sm.rows[i]].sigma;
      for (int j = 0; j < c; ++j) J(i, j) = sigma[i] * w->A(sm.rows[i], sm.columns[j]);
    }
    const Eigen::MatrixXd W = sigma.cwiseInverse().cwiseAbs2().asDiagonal();
    const Eigen::MatrixXd C = (J.transpose() * W * J).inverse();  // (27), (28)
    const Eigen::MatrixXd B = C * J.transpose() * W;               // (23)
    const Eigen::Matrix3d Ps = sm.G * C * sm.G.transpose();
    P += Ps;                                                       // (29)
    EXPECT_LT((r.sensors[s].covariance - Ps).norm(), 1e-9 * Ps.norm());
    // (33)–(35): λ = ξ_b² τ_mm, literal τ_mm = W_mm, or τ_mm = (W (I − J B))_mm.
    const Eigen::MatrixXd tau = W * (Eigen::MatrixXd::Identity(m, m) - J * B);
    const Eigen::MatrixXd GB = sm.G * B;
    for (int i = 0; i < m; ++i)
      for (int q = 0; q < 3; ++q) {
        const double literal = std::abs(GB(q, i)) / std::sqrt(W(i, i));
        EXPECT_NEAR(r.sensors[s].slopes[i].slope[q], literal, 1e-8 * (1 + literal)) << s << " " << i << " " << q;
        if (tau(i, i) * sigma[i] * sigma[i] < 1e-10) continue;
        const double slope = std::abs(GB(q, i)) / std::sqrt(tau(i, i));
        EXPECT_NEAR(rr.sensors[s].slopes[i].slope[q], slope, 1e-8 * (1 + slope)) << s << " " << i << " " << q;
      }
  }
  EXPECT_LT((r.covariance - P).norm(), 1e-9 * P.norm());
  // The fused covariance uses all the window's information: it is smaller than the paper's.
  const Eigen::Matrix3d Pf = w->G * w->Hinv * w->G.transpose();
  EXPECT_LT(Pf.trace(), r.covariance.trace());

  // evaluatePaper: the fused tests' λ_a (at each mode's P_MD) with the paper's ξ and slopes, eqs. (30)–(42).
  FusedAnalysis fa(*w->marginals, w->G);
  std::vector<BlockSpec> specs;
  for (const auto& sm : sensors) specs.push_back({sm.block, fa.rowsOf(sm.block), {}, {}, 1e-5, 1e-3});
  RiskConfig rc;
  rc.num_satellites = 6;
  const RiskAllocation alloc = allocateRisk(rc);
  const EpochIntegrity paper = evaluatePaper(fa, r, specs, alloc, 6.0);
  const EpochIntegrity fused = evaluateFused(fa, specs, alloc, 6.0);
  const Eigen::Vector3d xi = r.covariance.diagonal().cwiseSqrt();
  for (const ModeProtection& m : paper.levels.modes) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      const bool faulty = (sensors[s].block == SensorBlock::kGnss && m.mode.gnss()) ||
                          (sensors[s].block == SensorBlock::kImu && m.mode.imu()) ||
                          (sensors[s].block == SensorBlock::kVision && m.mode.vision());
      // λ_a at the mode's P_MD, capped by the specs' 1e-3.
      const double p_md = std::min(alloc.modes[m.mode.faulty].p_md_h, 1e-3);
      if (faulty) f += r.sensors[s].max_slope * std::sqrt(missedDetectionNonCentrality(paper.tests[s].threshold, paper.tests[s].dof, p_md));
    }
    const double k = alloc.modes[m.mode.faulty].k_md_h;
    EXPECT_NEAR(m.hpeb, std::hypot(k * xi[0] + f[0], k * xi[1] + f[1]), 1e-9 * m.hpeb) << m.mode.name();
  }
  std::cout << "[toy window] HPEB fused " << fused.levels.hpeb << " m, paper " << paper.levels.hpeb << " m\n";
}

// row_weight_scale: the rows solved alone with their own noise σ_i / s_i (a pseudorange whose
// correlated errors are states of the smoother: its whole error), against the dense equations
// with that W; and a scale vector of the wrong size is refused.
TEST(PaperMode, RowWeightScaleIsTheSensorAloneNoise) {
  auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 29);
  const SparseLinearSystem& sys = *w->system;
  const int k = w->epochs - 1;
  const int px = sys.blockOffset(sys.blockIndex(w->states[k]));
  const int pc = sys.blockOffset(sys.blockIndex(w->clocks[k]));
  PaperSensorModel sm;
  sm.block = SensorBlock::kGnss;
  for (int i = 0; i < sys.rows(); ++i)
    if (sys.rowInfo()[i].block == SensorBlock::kGnss && w->A.row(i).segment(px, 6).norm() > 0) sm.rows.push_back(i);
  sm.columns = {px, px + 1, px + 2, px + 3, px + 4, px + 5, pc};
  sm.G = Eigen::MatrixXd::Zero(3, 7);
  sm.G.leftCols(3).setIdentity();
  const int m = static_cast<int>(sm.rows.size()), c = static_cast<int>(sm.columns.size());
  for (int i = 0; i < m; ++i) sm.row_weight_scale.push_back(0.3 + 0.05 * i);  // σ_alone = σ / s
  const PaperModeResult r = paperMode(sys, {sm});

  Eigen::MatrixXd J(m, c);
  Eigen::VectorXd sigma_alone(m);
  for (int i = 0; i < m; ++i) {
    const double sigma = sys.rowInfo()[sm.rows[i]].sigma;
    sigma_alone[i] = sigma / sm.row_weight_scale[i];
    for (int j = 0; j < c; ++j) J(i, j) = sigma * w->A(sm.rows[i], sm.columns[j]);
  }
  const Eigen::MatrixXd W = sigma_alone.cwiseInverse().cwiseAbs2().asDiagonal();
  const Eigen::MatrixXd C = (J.transpose() * W * J).inverse();
  const Eigen::Matrix3d P = sm.G * C * sm.G.transpose();
  EXPECT_LT((r.covariance - P).norm(), 1e-9 * P.norm());
  const Eigen::MatrixXd GB = sm.G * C * J.transpose() * W;
  for (int i = 0; i < m; ++i)
    for (int q = 0; q < 3; ++q) {
      const double literal = std::abs(GB(q, i)) / std::sqrt(W(i, i));
      EXPECT_NEAR(r.sensors[0].slopes[i].slope[q], literal, 1e-8 * (1 + literal)) << i << " " << q;
    }
  // Noisier rows, larger covariance than with the system's σ.
  sm.row_weight_scale.clear();
  EXPECT_GT(P.trace(), paperMode(sys, {sm}).covariance.trace());
  sm.row_weight_scale.assign(static_cast<std::size_t>(m + 1), 1.0);
  EXPECT_THROW(paperMode(sys, {sm}), std::invalid_argument);
}
