#include "imgiv/integrity/separation_exclusion.h"

#include <limits>

#include "imgiv/core/chi_square.h"

namespace imgiv::integrity {

CandidateTest candidateTest(const SubSolution& sub, double p_fa) {
  CandidateTest t;
  t.statistic = sub.chi_square;
  t.dof = sub.dof;
  t.threshold = t.dof > 0 ? chiSquareThreshold(p_fa, t.dof) : std::numeric_limits<double>::infinity();
  t.consistent = sub.position_observable && t.dof > 0 && t.statistic <= t.threshold;
  return t;
}

int consistentCandidate(const std::vector<SubSolution>& candidates, double p_fa) {
  int best = -1;
  double best_ratio = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const CandidateTest t = candidateTest(candidates[k], p_fa);
    if (t.consistent && t.statistic / t.threshold < best_ratio) {
      best_ratio = t.statistic / t.threshold;
      best = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace imgiv::integrity
