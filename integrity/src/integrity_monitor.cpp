#include "imgiv/integrity/integrity_monitor.h"

#include <algorithm>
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
}  // namespace

EpochIntegrity evaluateFused(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks,
                             const RiskAllocation& allocation, double hal, double val) {
  EpochIntegrity out;
  runTests(analysis, blocks, out);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const BlockSpec& b = blocks[i];
    const auto& candidates = b.fault_rows.empty() ? b.test_rows : b.fault_rows;
    Eigen::Vector3d m = b.single_row_faults ? analysis.maxRowSlope(candidates, b.test_rows) : Eigen::Vector3d::Zero();
    if (!b.extra_faults.empty()) m = m.cwiseMax(maxSlope(analysis.slopes(b.extra_faults, b.test_rows)));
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
