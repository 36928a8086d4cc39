#include "imgiv/integrity/integrity_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace imgiv::integrity {

bool EpochIntegrity::anyFailed() const {
  return std::any_of(tests.begin(), tests.end(), [](const BlockTest& t) { return t.failed; });
}

namespace {
void runTests(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks, EpochIntegrity& out) {
  for (const BlockSpec& b : blocks) {
    out.tests.push_back(testBlock(b.block, b.test_rows, analysis.residuals(), analysis.redundancies(), b.p_fa));
    SensorFaultTerm t;
    t.block = b.block;
    t.lambda_a = minimumDetectableNonCentrality(out.tests.back(), b.p_md);
    out.terms.push_back(t);
  }
}

std::uint8_t bitOf(SensorBlock b) {
  switch (b) {
    case SensorBlock::kGnss: return FaultMode::kGnss;
    case SensorBlock::kImu: return FaultMode::kImu;
    case SensorBlock::kVision: return FaultMode::kVision;
    default: return 0;
  }
}

// Block i's extra faults against every block's test (BlockSpec::other_tests_detect). Into
// max_slope (which holds the single-row slopes): their own-test slopes, for a mode that holds
// no other block fault-free. Into with_other_tests, for each set of other blocks a mode can hold
// fault-free: max_u |K u|_q min_t √(λ_a,t / d_u,t) over the own test and theirs, and at least
// the single-row term of the own test.
void addOtherTestTerms(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks, std::size_t i,
                       Eigen::Vector3d& max_slope, EpochIntegrity& out) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<int>> tests;
  for (const BlockSpec& b : blocks) tests.push_back(b.test_rows);
  const std::vector<FaultDirection>& faults = blocks[i].extra_faults;
  const std::vector<FaultEffect> effects = analysis.faultEffects(faults, tests);
  SensorFaultTerm single_rows = out.terms[i];
  single_rows.max_slope = max_slope;
  const Eigen::Vector3d single_row_term = single_rows.term();
  // slopes[j][t]: fault j against test t. Only the axes a fault moves count (as before).
  std::vector<std::vector<FaultSlope>> slopes(effects.size());
  for (std::size_t j = 0; j < effects.size(); ++j)
    for (std::size_t t = 0; t < blocks.size(); ++t) slopes[j].push_back(analysis.slopeOf(effects[j], t, faults[j]));
  auto moves = [&](std::size_t j, int q) {
    return analysis.movesPosition(std::abs(effects[j].position_effect[q]), q, faults[j]);
  };
  // slope · √λ_a,t: the position error at the bias that test t detects with probability 1 − P_MD.
  auto termOf = [&](std::size_t j, std::size_t t, int q) {
    const double slope = slopes[j][t].slope[q], lambda = out.terms[t].lambda_a;
    return slope == 0.0 || lambda == 0.0 ? 0.0 : slope * std::sqrt(lambda);
  };
  for (std::size_t j = 0; j < effects.size(); ++j)
    for (int q = 0; q < 3; ++q)
      if (moves(j, q)) max_slope[q] = std::max(max_slope[q], slopes[j][i].slope[q]);
  const std::uint8_t own = bitOf(blocks[i].block);
  for (std::uint8_t others = 1; others < 8; ++others) {
    if (others & own) continue;
    std::vector<std::size_t> usable{i};
    for (std::size_t t = 0; t < blocks.size(); ++t)
      if (t != i && (bitOf(blocks[t].block) & others)) usable.push_back(t);
    Eigen::Vector3d term = single_row_term;
    for (std::size_t j = 0; j < effects.size(); ++j)
      for (int q = 0; q < 3; ++q) {
        if (!moves(j, q)) continue;
        double best = kInf;
        for (std::size_t t : usable) best = std::min(best, termOf(j, t, q));
        term[q] = std::max(term[q], best);
      }
    out.terms[i].with_other_tests.emplace_back(others, term);
  }
}

}  // namespace

EpochIntegrity evaluateFused(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks,
                             const RiskAllocation& allocation, double hal, double val) {
  EpochIntegrity out;
  runTests(analysis, blocks, out);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const BlockSpec& b = blocks[i];
    const auto& candidates = b.fault_rows.empty() ? b.test_rows : b.fault_rows;
    Eigen::Vector3d m = b.single_row_faults ? analysis.maxRowSlope(candidates, b.test_rows) : Eigen::Vector3d::Zero();
    if (!b.extra_faults.empty() && !b.other_tests_detect) m = m.cwiseMax(maxSlope(analysis.slopes(b.extra_faults, b.test_rows)));
    if (!b.extra_faults.empty() && b.other_tests_detect) addOtherTestTerms(analysis, blocks, i, m, out);
    out.terms[i].max_slope = m;
  }
  out.covariance = analysis.positionCovariance();
  out.levels = computeProtectionLevels(allocation, analysis.positionSigma(), out.terms, hal, val);
  return out;
}

EpochIntegrity evaluatePaper(const FusedAnalysis& analysis, const PaperModeResult& paper,
                             const std::vector<BlockSpec>& blocks, const RiskAllocation& allocation, double hal,
                             double val) {
  EpochIntegrity out;
  runTests(analysis, blocks, out);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const auto it = std::find_if(paper.sensors.begin(), paper.sensors.end(),
                                 [&](const PaperSensorResult& s) { return s.block == blocks[i].block; });
    if (it == paper.sensors.end())
      throw std::invalid_argument("evaluatePaper: no paper-mode result for block " + std::string(toString(blocks[i].block)));
    out.terms[i].max_slope = it->max_slope;
  }
  out.covariance = paper.covariance;
  out.levels = computeProtectionLevels(allocation, paper.positionSigma(), out.terms, hal, val);
  return out;
}

}  // namespace imgiv::integrity
