#pragma once
// Solution separation for a smoothing window (ARAIM's multiple-hypothesis solution separation,
// Blanch et al.; ARAIM ADD): the sub-solution without a fault mode's rows F, from the full
// factorization by the Woodbury identity, no new factorization. With A the whitened Jacobian,
// H = AᵀA, K = G H⁻¹ Aᵀ (FusedAnalysis::hatRows), e the post-fit residuals and
// S̃_FF = I − A_F H⁻¹ A_Fᵀ (the redundancy matrix of F):
//   H_F⁻¹ = H⁻¹ + H⁻¹ A_Fᵀ S̃_FF⁻¹ A_F H⁻¹                       (H_F = H − A_FᵀA_F)
//   Δ_F   = x̂_F − x̂ = −K_F S̃_FF⁻¹ e_F                            separation, ENU
//   P_F   = P + K_F S̃_FF⁻¹ K_Fᵀ,  cov(Δ_F) = P_F − P              (fault-free)
// K_F: K's columns of F. Where removing F leaves states that only F reads (landmarks seen
// only by removed vision rows), S̃_FF is singular along A_F n, n in the null space of H_F; K_F
// and e_F have no component there when G does not read those states, so a generalized inverse
// gives the same Δ_F and P_F. When G does read them, the position is not observable without F.
#include <vector>

#include <Eigen/Core>

#include "imgiv/integrity/fused_analysis.h"

namespace imgiv::integrity {

struct SubSolution {
  /// false: the position is not observable without the rows (separation and covariances unset).
  bool position_observable = false;
  Eigen::Vector3d separation = Eigen::Vector3d::Zero();       // Δ_F = x̂_F − x̂ (E, N, U)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();       // P_F
  Eigen::Matrix3d separation_covariance = Eigen::Matrix3d::Zero();  // P_F − P
  /// The sub-solution's own χ² over the window: the sum of its squared whitened post-fit
  /// residuals on the rows it keeps, RSS − e_Fᵀ S̃_FF⁺ e_F, and its degrees of freedom, the kept
  /// rows (those at the excluded factors' weight not counted) less the rank of the information
  /// (the window's n, less rank(S̃_FF) rows) — its consistency (separation_exclusion.h).
  double chi_square = 0.0;
  int dof = 0;
};

/// How a sub-solution is formed. kWoodbury: |F| right-hand sides of the window's factorization
/// and a dense |F| × |F| Cholesky factor of S̃_FF, or its eigendecomposition where S̃_FF is near
/// singular (few rows: a satellite). kRefactorize: a
/// sparse factorization of the other rows' information H_O on the columns they read (many rows:
/// the vision block, whose landmarks then leave the problem), held positive definite by an ε
/// of 1e-12 of its diagonal and refined four times against H_O itself; a position whose variance
/// still moves by more than 0.1 % in the last refinement (the ε's share does not shrink: a
/// direction no row of O observes) counts as not observable. kAuto: Woodbury up to 256 rows.
enum class SubSolutionMethod { kAuto, kWoodbury, kRefactorize };

/// The sub-solution of the window without removed_rows (rows of analysis.system(), each once).
SubSolution subSolution(const FusedAnalysis& analysis, const std::vector<int>& removed_rows,
                        SubSolutionMethod method = SubSolutionMethod::kAuto);

/// The sub-solutions without common_rows and each extra_rows[i] (disjoint from them): one
/// factorization of the window without the common rows (kRefactorize's), then each extra set by
/// the Woodbury identity on it — the modes that share a sensor block (every satellite together
/// with the vision block). Empty common_rows: subSolution of each extra set.
std::vector<SubSolution> subSolutions(const FusedAnalysis& analysis, const std::vector<int>& common_rows,
                                      const std::vector<std::vector<int>>& extra_rows);

/// The sub-solutions without each of the disjoint row sets groups[i] (the satellites) and, with
/// with_pairs, without each pair of them (ARAIM's satellite pairs, where the prior of two faulty
/// at once requires them), all by the Woodbury identity: one solve of |groups[i]| right-hand
/// sides per set, then per pair S̃ of the union from the two sets' own and their cross term
/// A_a H⁻¹ A_bᵀ = A_a X_b, with no further solve. Each set and each union is downdated by S̃'s
/// Cholesky factor where S̃ is well conditioned, by its eigendecomposition (subSolution's
/// generalized inverse) where not.
struct GroupSubSolutions {
  std::vector<SubSolution> single;  // single[i]: without groups[i]
  std::vector<SubSolution> pairs;   // without groups[a] and groups[b], a < b: (0,1), (0,2), …, (1,2), …
};
GroupSubSolutions groupSubSolutions(const FusedAnalysis& analysis, const std::vector<std::vector<int>>& groups,
                                    bool with_pairs);

}  // namespace imgiv::integrity
