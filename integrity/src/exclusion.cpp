#include "imgiv/integrity/exclusion.h"

#include <cmath>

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

}  // namespace imgiv::integrity
