#pragma once
// Exclusion helpers that need no physics: in a block whose test failed, the row with the
// largest normalized residual |e_m| / √r_m (the w-test of Baarda for an uncorrelated row),
// and the rows of the block sharing its id (a satellite, a feature, an interval). The
// caller removes them, re-solves and re-tests.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/row_info.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/integrity/fused_analysis.h"

namespace imgiv::integrity {

struct ExclusionCandidate {
  int row = -1;             // -1: no row with redundancy
  std::int64_t id = -1;     // the row's id
  double normalized_residual = 0.0;
  std::vector<int> group;   // the candidate rows sharing the id (the row alone when id = -1)
};

/// Among rows (those with r_m > min_redundancy), the largest |e_m| / √r_m.
ExclusionCandidate largestNormalizedResidual(const std::vector<int>& rows, const Eigen::VectorXd& residuals,
                                             const Eigen::VectorXd& redundancies, const std::vector<RowInfo>& info,
                                             double min_redundancy = 1e-6);

/// The w-test of a multi-row fault u (a satellite's constant bias over the window):
/// w_u = uᵀ e / √(uᵀ S̃ u), N(0, 1) without fault (S̃ is a projector, so uᵀ S̃ u = ‖S̃ u‖²).
/// Returns |w_u| per fault; the largest names the group to exclude.
std::vector<double> groupWTests(const FusedAnalysis& analysis, const std::vector<FaultDirection>& faults);

/// The factors (handles, sorted, unique) that own the given rows: what the caller removes
/// before re-solving.
std::vector<FactorHandle> factorsOfRows(const SparseLinearSystem& system, const std::vector<int>& rows);

}  // namespace imgiv::integrity
