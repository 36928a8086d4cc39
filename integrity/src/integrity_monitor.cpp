#include "imgiv/integrity/integrity_monitor.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdint>
#include <map>
#include <limits>
#include <stdexcept>
#include <string>

namespace imgiv::integrity {

bool EpochIntegrity::anyFailed() const {
  return std::any_of(tests.begin(), tests.end(), [](const BlockTest& t) { return t.failed; });
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint8_t bitOf(SensorBlock b) {
  switch (b) {
    case SensorBlock::kGnss: return FaultMode::kGnss;
    case SensorBlock::kImu: return FaultMode::kImu;
    case SensorBlock::kVision: return FaultMode::kVision;
    default: return 0;
  }
}

// What a block's faults give before λ_a: per-axis max slopes against the block's own test, and,
// with BlockSpec::other_tests_detect, the multi-row faults' slopes against every test.
struct BlockFaults {
  Eigen::Vector3d single_rows = Eigen::Vector3d::Zero();  // the single rows' and subspaces' max slope
  Eigen::Vector3d max_slope = Eigen::Vector3d::Zero();    // single rows and the multi-row faults
  Eigen::Vector3d pair_slope = Eigen::Vector3d::Zero();   // two satellite faults at once (pair mode)
  bool other_tests = false;
  std::vector<std::vector<FaultSlope>> slopes;            // [fault][test]
  std::vector<std::array<bool, 3>> moves;                 // [fault][axis]
  WorstFault worst;                                       // among the fault subspaces
  std::vector<WorstFault> subspace_worst;                 // of each fault subspace
  WorstGroupFault group_worst;                            // among the row groups
  WorstFault union_worst;                                 // among the subspace unions' members
};

// The subspace's worst horizontal direction into worst when its slope is the largest so far.
void keepWorst(const SubspaceSlope& s, int index, WorstFault& worst) {
  const int q = worseHorizontalAxis(s, worst.slope);
  if (q >= 0) worst = {index, q, s.slope[q], s.argmax[static_cast<std::size_t>(q)].normalized()};
}

// The P_MDs the allocated modes with a faulty sensor use, ascending.
std::vector<double> modePmds(const RiskAllocation& allocation) {
  std::vector<double> p;
  for (const ModeAllocation& m : allocation.modes)
    if (m.allocated && m.mode.faulty != 0) {
      p.push_back(m.p_md_h);
      p.push_back(m.p_md_v);
    }
  if (allocation.pairs.allocated) {
    p.push_back(allocation.pairs.p_md_h);
    p.push_back(allocation.pairs.p_md_v);
  }
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  return p;
}

class TermBuilder {
 public:
  TermBuilder(const std::vector<BlockSpec>& blocks, const std::vector<BlockTest>& tests,
              const std::vector<BlockFaults>& faults)
      : blocks_(blocks), tests_(tests), faults_(faults) {}

  double lambda(std::size_t t, double p_md) {
    const double p = std::min(p_md, blocks_[t].p_md);
    const auto key = std::make_pair(t, p);
    const auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    // P_MD = 1: the mode's conditional budget is ≥ 1, no fault needs detecting (λ_a = 0).
    return cache_[key] = p >= 1.0 ? 0.0 : minimumDetectableNonCentrality(tests_[t], p);
  }

  // The terms at one P_MD: max_slope √λ_a of the own test, and for the multi-row faults that
  // other tests may detect, max_u |K u|_q min_t √(λ_a,t / d_u,t) per set of fault-free blocks.
  std::vector<SensorFaultTerm> at(double p_md) {
    std::vector<SensorFaultTerm> out;
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      SensorFaultTerm t;
      t.block = blocks_[i].block;
      t.max_slope = faults_[i].max_slope;
      t.lambda_a = lambda(i, p_md);
      t.pair_slope = faults_[i].pair_slope;
      if (faults_[i].other_tests) addOtherTestTerms(i, p_md, t);
      out.push_back(std::move(t));
    }
    return out;
  }

 private:
  // BlockSpec::other_tests_detect: for each set of other blocks a mode can hold fault-free, the
  // term over the own test and theirs, at least the single-row term of the own test. slope ·
  // √λ_a,t is the position error at the bias that test t detects with probability 1 − P_MD.
  void addOtherTestTerms(std::size_t i, double p_md, SensorFaultTerm& out) {
    const BlockFaults& f = faults_[i];
    SensorFaultTerm single = out;
    single.max_slope = f.single_rows;
    const Eigen::Vector3d single_row_term = single.term();
    auto termOf = [&](std::size_t j, std::size_t t, int q) {
      const double slope = f.slopes[j][t].slope[q], l = lambda(t, p_md);
      return slope == 0.0 || l == 0.0 ? 0.0 : slope * std::sqrt(l);
    };
    const std::uint8_t own = bitOf(blocks_[i].block);
    for (std::uint8_t others = 1; others < 8; ++others) {
      if (others & own) continue;
      std::vector<std::size_t> usable{i};
      for (std::size_t t = 0; t < blocks_.size(); ++t)
        if (t != i && (bitOf(blocks_[t].block) & others)) usable.push_back(t);
      Eigen::Vector3d term = single_row_term;
      for (std::size_t j = 0; j < f.slopes.size(); ++j)
        for (int q = 0; q < 3; ++q) {
          if (!f.moves[j][static_cast<std::size_t>(q)]) continue;
          double best = kInf;
          for (std::size_t t : usable) best = std::min(best, termOf(j, t, q));
          term[q] = std::max(term[q], best);
        }
      out.with_other_tests.emplace_back(others, term);
    }
  }

  const std::vector<BlockSpec>& blocks_;
  const std::vector<BlockTest>& tests_;
  const std::vector<BlockFaults>& faults_;
  std::map<std::pair<std::size_t, double>, double> cache_;
};

// The rows of candidates that no group holds (their single-row faults are not in a group's subspace).
std::vector<int> rowsInNoGroup(const std::vector<int>& candidates, const std::vector<std::vector<int>>& groups) {
  std::vector<int> grouped;
  for (const auto& g : groups) grouped.insert(grouped.end(), g.begin(), g.end());
  std::sort(grouped.begin(), grouped.end());
  std::vector<int> rest;
  for (int r : candidates)
    if (!std::binary_search(grouped.begin(), grouped.end(), r)) rest.push_back(r);
  return rest;
}

// Every member of the block's subspace unions against the own test: its slope into the max,
// the worst horizontal member into union_worst (coefficients over the union's basis).
void addSubspaceUnions(const FusedAnalysis& analysis, const BlockSpec& b, BlockFaults& out) {
  for (std::size_t j = 0; j < b.subspace_unions.size(); ++j) {
    const SubspaceUnion& u = b.subspace_unions[j];
    const std::vector<SubspaceSlope> members = memberSubspaceSlopes(analysis, u, b.test_rows);
    for (std::size_t a = 0; a < members.size(); ++a) {
      out.single_rows = out.single_rows.cwiseMax(members[a].slope);
      const int q = worseHorizontalAxis(members[a], out.union_worst.slope);
      if (q < 0) continue;
      const Eigen::VectorXd c = u.members[a] * members[a].argmax[static_cast<std::size_t>(q)];
      out.union_worst = {static_cast<int>(j), q, members[a].slope[q], c.normalized()};
    }
  }
}

// Block i's faults: the single rows and the multi-row faults against the own test, and with
// other_tests_detect the multi-row faults against every block's test.
BlockFaults blockFaults(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks, std::size_t i,
                        bool pairs_monitored) {
  const BlockSpec& b = blocks[i];
  BlockFaults out;
  if (pairs_monitored && b.block == SensorBlock::kGnss)
    out.pair_slope = worstPairSlope(analysis, b.satellite_faults, b.test_rows);
  const auto& candidates = b.fault_rows.empty() ? b.test_rows : b.fault_rows;
  if (b.all_rows_fault) {
    out.single_rows = allRowsSlope(analysis, b.test_rows).slope;
    if (b.single_row_faults && !b.fault_rows.empty())
      out.single_rows = out.single_rows.cwiseMax(analysis.maxRowSlope(b.fault_rows, b.test_rows));
  } else if (b.single_row_faults && !b.row_groups.empty()) {
    RowGroupSlope groups = rowGroupSlope(analysis, b.row_groups, b.test_rows);
    out.single_rows = groups.slope;
    out.group_worst = std::move(groups.worst);
    const std::vector<int> rest = rowsInNoGroup(candidates, b.row_groups);
    if (!rest.empty()) out.single_rows = out.single_rows.cwiseMax(analysis.maxRowSlope(rest, b.test_rows));
  } else if (b.single_row_faults) {
    out.single_rows = analysis.maxRowSlope(candidates, b.test_rows);
  }
  out.max_slope = out.single_rows;
  // The subspaces' worst directions against the own test (with other_tests_detect too: the floor).
  for (std::size_t j = 0; j < b.fault_subspaces.size(); ++j) {
    const SubspaceSlope s = subspaceSlope(analysis, b.fault_subspaces[j], b.test_rows);
    out.single_rows = out.single_rows.cwiseMax(s.slope);
    keepWorst(s, static_cast<int>(j), out.worst);
    out.subspace_worst.emplace_back();
    keepWorst(s, static_cast<int>(j), out.subspace_worst.back());
  }
  addSubspaceUnions(analysis, b, out);
  out.max_slope = out.single_rows;
  if (b.extra_faults.empty()) return out;
  if (!b.other_tests_detect) {
    out.max_slope = out.max_slope.cwiseMax(maxSlope(analysis.slopes(b.extra_faults, b.test_rows)));
    return out;
  }
  out.other_tests = true;
  std::vector<std::vector<int>> tests;
  for (const BlockSpec& s : blocks) tests.push_back(s.test_rows);
  const std::vector<FaultEffect> effects = analysis.faultEffects(b.extra_faults, tests);
  for (std::size_t j = 0; j < effects.size(); ++j) {
    std::vector<FaultSlope> sl;
    for (std::size_t t = 0; t < blocks.size(); ++t) sl.push_back(analysis.slopeOf(effects[j], t, b.extra_faults[j]));
    std::array<bool, 3> mv{};
    for (int q = 0; q < 3; ++q) {
      mv[static_cast<std::size_t>(q)] =
          analysis.movesPosition(std::abs(effects[j].position_effect[q]), q, b.extra_faults[j]);
      if (mv[static_cast<std::size_t>(q)]) out.max_slope[q] = std::max(out.max_slope[q], sl[i].slope[q]);
    }
    out.slopes.push_back(std::move(sl));
    out.moves.push_back(mv);
  }
  return out;
}

std::vector<BlockTest> runTests(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks) {
  std::vector<BlockTest> tests;
  for (const BlockSpec& b : blocks)
    tests.push_back(testBlock(b.block, b.test_rows, analysis.residuals(), analysis.redundancies(), b.p_fa));
  return tests;
}

// The terms at every P_MD of the allocation, and the levels from them.
void finishLevels(const std::vector<BlockSpec>& blocks, const std::vector<BlockFaults>& faults,
                  const RiskAllocation& allocation, const Eigen::Vector3d& xi, double hal, double val,
                  EpochIntegrity& out) {
  TermBuilder builder(blocks, out.tests, faults);
  std::vector<double> pmds = modePmds(allocation);
  if (pmds.empty()) pmds.push_back(1.0);
  for (double p : pmds) out.terms_at_p_md.emplace_back(p, builder.at(p));
  out.terms = out.terms_at_p_md.front().second;
  const FaultTermsAt terms_at = [&](double p_md) -> const std::vector<SensorFaultTerm>& {
    for (const auto& [p, t] : out.terms_at_p_md)
      if (p == p_md) return t;
    throw std::logic_error("evaluateFused: no terms at P_MD " + std::to_string(p_md));
  };
  out.levels = computeProtectionLevels(allocation, xi, terms_at, hal, val);
}

}  // namespace

EpochIntegrity evaluateFused(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks,
                             const RiskAllocation& allocation, double hal, double val) {
  EpochIntegrity out;
  out.tests = runTests(analysis, blocks);
  std::vector<BlockFaults> faults;
  for (std::size_t i = 0; i < blocks.size(); ++i)
    faults.push_back(blockFaults(analysis, blocks, i, allocation.pairs.allocated));
  for (const BlockFaults& f : faults) {
    out.worst_faults.push_back(f.worst);
    out.subspace_worst_faults.push_back(f.subspace_worst);
    out.worst_groups.push_back(f.group_worst);
    out.worst_union_faults.push_back(f.union_worst);
  }
  out.covariance = analysis.positionCovariance();
  finishLevels(blocks, faults, allocation, analysis.positionSigma(), hal, val, out);
  return out;
}

EpochIntegrity evaluatePaper(const FusedAnalysis& analysis, const PaperModeResult& paper,
                             const std::vector<BlockSpec>& blocks, const RiskAllocation& allocation, double hal,
                             double val) {
  EpochIntegrity out;
  out.tests = runTests(analysis, blocks);
  std::vector<BlockFaults> faults(blocks.size());
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const auto it = std::find_if(paper.sensors.begin(), paper.sensors.end(),
                                 [&](const PaperSensorResult& s) { return s.block == blocks[i].block; });
    if (it == paper.sensors.end())
      throw std::invalid_argument("evaluatePaper: no paper-mode result for block " + std::string(toString(blocks[i].block)));
    faults[i].max_slope = it->max_slope;
  }
  out.covariance = paper.covariance;
  finishLevels(blocks, faults, allocation, paper.positionSigma(), hal, val, out);
  return out;
}

}  // namespace imgiv::integrity
