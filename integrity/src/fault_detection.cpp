#include "imgiv/integrity/fault_detection.h"

#include <cmath>

#include "imgiv/core/chi_square.h"

namespace imgiv::integrity {

BlockTest testBlock(SensorBlock block, const std::vector<int>& rows, const Eigen::VectorXd& residuals,
                    const Eigen::VectorXd& redundancies, double p_fa) {
  BlockTest t;
  t.block = block;
  t.rows = rows;
  t.p_fa = p_fa;
  for (int r : rows) {
    t.statistic += residuals[r] * residuals[r];  // eqs. (9), (12), (13)
    t.redundancy += redundancies[r];
  }
  t.dof = static_cast<int>(std::lround(t.redundancy));
  t.threshold = chiSquareThreshold(p_fa, t.dof);
  t.testable = t.dof > 0;
  t.failed = t.testable && t.statistic > t.threshold;
  return t;
}

double minimumDetectableNonCentrality(const BlockTest& test, double p_md) {
  return missedDetectionNonCentrality(test.threshold, test.dof, p_md);
}

}  // namespace imgiv::integrity
