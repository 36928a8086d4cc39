#pragma once
// The worst fault of any vector on the rows of one group (docs/integrity.md, "Fault hypotheses"):
// a vision feature (all rows of one landmark in the test window) or a frame (all rows of one
// keyframe's observations), or a satellite (its rows of the window, older than the test's too).
// For a group J (T: the test rows) the fault u on J moves axis q by
// k_Jᵀ u (k_J = (K_q)_J) and puts d_u = uᵀ D_J u into the test, D_J = (S̃_TJ)ᵀ S̃_TJ, so
//   slope_q,J² = max_u (k_Jᵀ u)² / (uᵀ D_J u) = k_Jᵀ D_J⁺ k_J
// (∞ where a direction the test does not see moves the position), the max over the groups the
// block's slope. Exactly, D_J needs a solve per row of J (subspaceSlope over J's unit rows); so the
// groups are ranked by an upper bound without a solve, from the rows J' ⊂ J that the selected
// inverse reads (FusedAnalysis::groupResiduals) and T holds: B_J = (S̃_J'J)ᵀ S̃_J'J ≼ D_J, hence
// k_Jᵀ B_J⁺ k_J ≥ slope_q,J², and a group is solved only while its bound can beat the running max.
// Groups larger than exact_limit rows (a frame) get the bound of a test over J alone instead,
// k_Jᵀ (S̃_JJ²)⁺ k_J ≥ slope_q,J² (allRowsSlope with J as its test rows: exact for that test,
// conservative for the block's test over T, which also sees what the fault leaves on T \ J).
// That bound factorizes the information without J's rows, a sparse factorization per group;
// the exact form costs |J| solves in one chunk of FusedAnalysis::faultGram. The default limit is
// that chunk's size: a satellite's pseudoranges and Dopplers over 16 keyframes are solved exactly.
#include <vector>

#include <Eigen/Core>

#include "imgiv/integrity/fused_analysis.h"

namespace imgiv::integrity {

/// The worst horizontal fault among the groups solved exactly (a user tests the bound along it:
/// IntegrityReport::gnss_worst, vision_worst): the group's index, the axis (0 E, 1 N) of the
/// largest slope, and u on the group's rows (the argmax of (k_Jᵀ u)² / d_u, subspaceSlope over
/// its unit rows), scaled to ‖u‖ = 1 (its sign arbitrary: −u is as bad). Groups over exact_limit
/// rows have a bound, not an argmax, and are not candidates. group −1: none with a finite slope > 0.
struct WorstGroupFault {
  int group = -1;
  int axis = -1;
  double slope = 0.0;    // |(K u)_q| / √d_u of the unit u
  FaultDirection fault;  // rows: the group's, in its order
};

struct RowGroupSlope {
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();  // per axis E, N, U: the max over the groups
  WorstGroupFault worst;
  int exact = 0;         // groups solved exactly (subspaceSlope)
  int bounded = 0;       // groups whose bound could not beat the running max (never solved)
  int large_groups = 0;  // groups over exact_limit rows (the bound of a test over the group alone)
};

/// The bound k_Jᵀ B_J⁺ k_J of one group per axis (its square root), from groupResiduals over the
/// rows J' ∩ T (T: sorted_test_rows, ascending); ∞ on an axis moved by a direction B_J does not see.
Eigen::Vector3d rowGroupSlopeBound(const FusedAnalysis& analysis, const std::vector<int>& group,
                                   const std::vector<int>& sorted_test_rows);

/// The max over groups of the worst fault on the group's rows, against the test over test_rows.
/// A group may hold rows outside the test (a satellite's rows older than the test window): they
/// move the solution, and so the position and the test's residuals, without being tested
/// themselves; such a group is always solved exactly (subspaceSlope), whatever its size.
RowGroupSlope rowGroupSlope(const FusedAnalysis& analysis, const std::vector<std::vector<int>>& groups,
                            const std::vector<int>& test_rows,
                            int exact_limit = static_cast<int>(FusedAnalysis::kGramFaults));

}  // namespace imgiv::integrity
