#pragma once
// The worst fault on all rows of a test (docs/integrity.md, "Fault subspaces"): the paper's
// vision fault moves every feature, so the fault is any whitened vector u on the test rows T,
// and it contains every smaller vision fault (one row, one feature, one frame). With
// S̃_TT = I − A_T H⁻¹ A_Tᵀ and k_q = (K_q)_T, u moves axis q by k_qᵀ u and puts
// d_u = ‖S̃_TT u‖² into the test, so (D = S̃_TT², k_q ⊥ its null space)
//   slope_q² = max_u (k_qᵀ u)² / d_u = k_qᵀ D⁺ k_q = ‖z_q‖²,  z_q = S̃_TT⁺ k_q.
// Not the solution-separation variance difference k_qᵀ S̃_TT⁻¹ k_q = σ²_q(without T) − σ²_q:
// that is the form for a test over all rows; the block test sees only T, and D ≼ S̃_TT.
// The cheap exact form, from H_O = A_OᵀA_O (O: the rows outside T; H = H_O + A_TᵀA_T) by
// S̃_TT⁻¹ A_T H⁻¹ = A_T H_O⁻¹ (push-through):
//   z_q = A_T (w_q + n_q),  H_O w_q = g_qᵀ,  n_q = argmin over null(H_O) of ‖A_T (w_q + n_q)‖,
// where null(H_O) is spanned by the columns no row of O reads (the landmarks: only vision
// rows read them), so n_q is a least-squares projection per group of landmarks tied by rows,
// and H_O is one sparse factorization over the other columns. The worst fault itself:
// u_q = z_q + A_T w'_q with H_O w'_q = A_Tᵀ z_q (S̃_TT u_q = z_q, ratio ‖z_q‖²).
// Rows of O kept at the excluded factors' negligible weight (RowRole::kExcluded) stay in H_O, so
// that H = H_O + A_TᵀA_T holds exactly (left out, the states only they tie to the rest would be
// held by the ε of the factorization instead).
#include <array>
#include <vector>

#include <Eigen/Core>

#include "imgiv/integrity/fused_analysis.h"

namespace imgiv::integrity {

struct AllRowsSlope {
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();  // per axis E, N, U (+∞: H_O singular where G reads)
  /// Per axis, the worst fault u_q on the test rows (with_argmax only; empty where the slope is 0 or ∞).
  std::array<FaultDirection, 3> argmax;
};

/// The worst fault of every direction on test_rows, against the test over test_rows.
/// with_argmax: also the worst faults (one more pair of solves; the monitor needs the slopes only).
AllRowsSlope allRowsSlope(const FusedAnalysis& analysis, const std::vector<int>& test_rows, bool with_argmax = false);

}  // namespace imgiv::integrity
