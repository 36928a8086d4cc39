#include "imgiv/integrity/exclusion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imgiv::integrity {

ExclusionCandidate largestNormalizedResidual(const std::vector<int>& rows, const Eigen::VectorXd& residuals,
                                             const Eigen::VectorXd& redundancies, const std::vector<RowInfo>& info,
                                             double min_redundancy) {
  ExclusionCandidate c;
  for (int r : rows) {
    if (!(redundancies[r] > min_redundancy)) continue;
    const double w = std::abs(residuals[r]) / std::sqrt(redundancies[r]);
    if (c.row < 0 || w > c.normalized_residual) {
      c.row = r;
      c.normalized_residual = w;
    }
  }
  if (c.row < 0) return c;
  c.id = info[c.row].id;
  if (c.id < 0) {
    c.group = {c.row};
  } else {
    for (int r : rows)
      if (info[r].id == c.id && info[r].block == info[c.row].block) c.group.push_back(r);
  }
  return c;
}

std::vector<double> groupWTests(const FusedAnalysis& analysis, const std::vector<FaultDirection>& faults) {
  std::vector<int> all(analysis.system().rows());
  for (int i = 0; i < static_cast<int>(all.size()); ++i) all[i] = i;
  const std::vector<FaultSlope> s = analysis.slopes(faults, all);  // noncentrality = ‖S̃ u‖²
  std::vector<double> w(faults.size(), 0.0);
  for (std::size_t j = 0; j < faults.size(); ++j) {
    double ue = 0.0;
    for (std::size_t i = 0; i < faults[j].rows.size(); ++i)
      ue += faults[j].values[static_cast<Eigen::Index>(i)] * analysis.residuals()[faults[j].rows[i]];
    w[j] = s[j].noncentrality > 0.0 ? std::abs(ue) / std::sqrt(s[j].noncentrality) : 0.0;
  }
  return w;
}

std::vector<FactorHandle> factorsOfRows(const SparseLinearSystem& system, const std::vector<int>& rows) {
  const int nf = static_cast<int>(system.factorHandles().size());
  std::vector<FactorHandle> out;
  for (int r : rows) {
    if (r < 0 || r >= system.rows()) throw std::out_of_range("factorsOfRows: row " + std::to_string(r) + " outside the system");
    // The last factor whose first row is ≤ r.
    int lo = 0, hi = nf - 1;
    while (lo < hi) {
      const int mid = (lo + hi + 1) / 2;
      if (system.factorRowOffset(mid) <= r) lo = mid;
      else hi = mid - 1;
    }
    out.push_back(system.factorHandles()[lo]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace imgiv::integrity
