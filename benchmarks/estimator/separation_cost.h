#pragma once
// The cost of solution separation's sub-solutions on one keyframe's window of the real
// estimator (GNSS error states on, integrity on), against a re-solve per fault mode: the modes
// of estimator/src/integrity_separation.cpp — G (each satellite: its measurement rows in the
// window), I (the IMU rows of the test window's keyframes), V (every vision row), GI, GV, GIV
// (each satellite with those rows) and IV — formed
//  * as the estimator forms them: `subSolutions` (one reduced factorization of the window
//    without I, V or both, then a Woodbury downdate per satellite; the G modes by Woodbury on
//    the window's own factorization), and
//  * each mode by itself with `SubSolutionMethod::kRefactorize`: the other rows' information
//    assembled, factorized afresh and solved (with its refinements), one per mode.
// The window is re-linearized at the estimator's values and factorized once outside the timing
// (the integrity step has that factorization already); the newest keyframe's position columns
// stand for G. CPU medians of interleaved rounds.
#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "bench_report.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/estimator/estimator.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/solution_separation.h"

namespace imgiv::bench {

struct SeparationCost {
  bool done = false;
  int unknowns = 0, rows = 0, satellites = 0, modes = 0;
  double shared_s = 0.0, resolve_s = 0.0;  // all sub-solutions of the keyframe, CPU medians
  double max_difference_m = 0.0;           // largest |Δ_shared − Δ_resolve| over the modes and axes
};

namespace separation_cost_detail {

inline bool isMeasurement(const RowInfo& i) { return i.role == RowRole::kMeasurement; }

inline std::uint64_t newestKeyframe(const SparseLinearSystem& sys) {
  std::uint64_t newest = 0;
  for (Key k : sys.keys())
    if (symbolChr(k) == 'p') newest = std::max(newest, symbolIndex(k));
  return newest;
}

// The rows of the IMU factors whose newest keyframe is among the last `window` ones.
inline std::vector<int> imuTestRows(const SparseLinearSystem& sys, const FactorGraph& graph, int window) {
  const std::uint64_t newest = newestKeyframe(sys);
  std::vector<int> rows;
  const auto& handles = sys.factorHandles();
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const Factor& f = *graph.at(handles[i]);
    if (f.block() != SensorBlock::kImu || !isMeasurement(f.row(0))) continue;
    std::uint64_t kf = 0;
    for (Key k : f.keys())
      if (symbolChr(k) == 'p') kf = std::max(kf, symbolIndex(k));
    if (kf + static_cast<std::uint64_t>(window) <= newest) continue;
    for (int j = 0; j < f.dim(); ++j) rows.push_back(sys.factorRowOffset(static_cast<int>(i)) + j);
  }
  return rows;
}

}  // namespace separation_cost_detail

inline SeparationCost separationCost(const estimator::Estimator& est, int window_epochs, int rounds = 5) {
  namespace d = separation_cost_detail;
  using integrity::SubSolution;
  SparseLinearSystem sys(est.graph(), est.values());
  sys.linearize(est.values());
  CholmodFactorization chol;
  chol.analyze(sys);
  chol.factorize(sys);
  const Marginals marginals(sys, chol);
  const std::uint64_t newest = d::newestKeyframe(sys);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3, sys.dimension());
  G.middleCols(sys.blockOffset(sys.blockIndex(Symbol('p', newest))), 3).setIdentity();
  const integrity::FusedAnalysis fa(marginals, G);
  std::map<std::int64_t, std::vector<int>> by_satellite;
  for (int r : fa.rowsOf(SensorBlock::kGnss, [](int, const RowInfo& i) { return d::isMeasurement(i) && i.id >= 0; }))
    by_satellite[sys.rowInfo()[static_cast<std::size_t>(r)].id].push_back(r);
  std::vector<std::vector<int>> satellites;
  for (auto& [id, rows] : by_satellite) satellites.push_back(rows);
  const std::vector<int> imu = d::imuTestRows(sys, est.graph(), window_epochs);
  const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision, [](int, const RowInfo& i) { return d::isMeasurement(i); });
  std::vector<int> both = imu;
  both.insert(both.end(), vision.begin(), vision.end());
  const std::vector<std::vector<int>> commons = {{}, imu, vision, both};  // G, GI, GV, GIV
  const std::vector<const std::vector<int>*> singles = {&imu, &vision, &both};  // I, V, IV
  auto shared = [&] {
    std::vector<SubSolution> out;
    for (const auto& c : commons)
      for (SubSolution& s : integrity::subSolutions(fa, c, satellites)) out.push_back(std::move(s));
    for (const std::vector<int>* rows : singles) out.push_back(integrity::subSolution(fa, *rows));
    return out;
  };
  auto resolve = [&] {
    std::vector<SubSolution> out;
    for (const auto& c : commons)
      for (const auto& sat : satellites) {
        std::vector<int> rows = c;
        rows.insert(rows.end(), sat.begin(), sat.end());
        out.push_back(integrity::subSolution(fa, rows, integrity::SubSolutionMethod::kRefactorize));
      }
    for (const std::vector<int>* rows : singles)
      out.push_back(integrity::subSolution(fa, *rows, integrity::SubSolutionMethod::kRefactorize));
    return out;
  };
  SeparationCost c;
  std::vector<double> t_shared, t_resolve;
  std::vector<SubSolution> a, b;
  for (int i = 0; i < rounds; ++i) {
    const double c0 = cpuSeconds();
    a = shared();
    const double c1 = cpuSeconds();
    b = resolve();
    t_shared.push_back(c1 - c0);
    t_resolve.push_back(cpuSeconds() - c1);
  }
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].position_observable && b[k].position_observable)
      c.max_difference_m = std::max(c.max_difference_m, (a[k].separation - b[k].separation).cwiseAbs().maxCoeff());
  c.done = true;
  c.unknowns = sys.dimension();
  c.rows = sys.rows();
  c.satellites = static_cast<int>(satellites.size());
  c.modes = static_cast<int>(a.size());
  c.shared_s = median(t_shared);
  c.resolve_s = median(t_resolve);
  return c;
}

}  // namespace imgiv::bench
