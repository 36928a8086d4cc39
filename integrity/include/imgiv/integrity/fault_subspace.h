#pragma once
// The worst fault of a subspace (docs/integrity.md, "Fault subspaces"). A fault that can be any
// u = U c, c ∈ ℝᵖ (U: p whitened basis directions, e.g. an accelerometer and a gyroscope step on
// each axis over the test window), moves axis q by (K u)_q = k_qᵀ c and puts d_u = cᵀ D c into the
// test, D = (S̃U)_Tᵀ (S̃U)_T over the test rows T. Its worst slope per axis is
//   slope_q² = max_c (k_qᵀ c)² / (cᵀ D c),
// the largest eigenvalue of the generalized problem k_q k_qᵀ c = μ D c, which has rank one:
// with W the D-eigenvectors in the metric R = UᵀU (Wᵀ R W = I, Wᵀ D W = diag(m)),
//   slope_q² = Σ_j (k_qᵀ w_j)² / m_j,   argmax c ∝ Σ_j w_j (k_qᵀ w_j) / m_j;
// a direction with m_j ≤ 1e-12 (the test sees almost none of it) that moves the position by more
// than round-off (FusedAnalysis::movesPosition) makes the slope ∞. Directions of U that are
// linearly dependent (R singular) are dropped first. D is the Gram matrix of the basis' test
// residuals (FusedAnalysis::faultGram: one chunk of solves for up to 32 directions); for more,
// from faultEffects of the basis and of the pairwise sums u_a + u_b (d_{a+b} = d_a + d_b + 2 D_ab).
#include <array>
#include <vector>

#include <Eigen/Core>

#include "imgiv/integrity/fused_analysis.h"

namespace imgiv::integrity {

struct SubspaceSlope {
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();  // per axis E, N, U
  /// Per axis, the coefficients c of the worst direction u = U c (zero where slope is 0 or ∞).
  std::array<Eigen::VectorXd, 3> argmax;
  Eigen::MatrixXd noncentrality;  // D (p × p)
  Eigen::MatrixXd effects;        // K U (3 × p)
};

/// The horizontal axis (0 E, 1 N) of s's largest finite slope above `above` with a non-zero
/// argmax; −1 when neither is (a block's worst direction so far: WorstFault, WorstGroupFault).
int worseHorizontalAxis(const SubspaceSlope& s, double above);

/// u_a + u_b on the union of their rows.
FaultDirection sumOfFaults(const FaultDirection& a, const FaultDirection& b);
/// Σ_j c_j basis_j on the union of their rows.
FaultDirection combineFaults(const std::vector<FaultDirection>& basis, const Eigen::VectorXd& c);

SubspaceSlope subspaceSlope(const FusedAnalysis& analysis, const std::vector<FaultDirection>& basis,
                            const std::vector<int>& test_rows);

/// A union of subspaces of one basis' span: member a is U_a = U M_a (M_a: p × p_a coefficients),
/// e.g. a satellite fault that starts at any of several keyframes (persisting_fault.h).
struct SubspaceUnion {
  std::vector<FaultDirection> basis;
  std::vector<Eigen::MatrixXd> members;
};

/// subspaceSlope of every member of the union, from one Gram of its basis (one chunk of solves
/// for up to kGramFaults directions): D_a = M_aᵀ D M_a, K U_a = (K U) M_a, R_a = M_aᵀ R M_a; each
/// argmax in its member's coordinates (u = U M_a c).
std::vector<SubspaceSlope> memberSubspaceSlopes(const FusedAnalysis& analysis, const SubspaceUnion& subspaces,
                                                const std::vector<int>& test_rows);

/// Two faults at once (e.g. two satellites, each a bias over its rows; faults on disjoint rows):
/// per axis the max over every pair a < b of the worst direction of span(u_a, u_b), from one
/// subspaceSlope of all of them (D and K U of the pair are its 2 × 2 and 3 × 2 parts):
/// slope_q,ab² = k_abᵀ D_ab⁻¹ k_ab in the normalized basis u / ‖u‖, ∞ where a direction with
/// d ≤ 1e-12 moves the position by more than round-off.
Eigen::Vector3d worstPairSlope(const FusedAnalysis& analysis, const std::vector<FaultDirection>& faults,
                               const std::vector<int>& test_rows);

}  // namespace imgiv::integrity
