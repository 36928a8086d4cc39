#pragma once
// CholmodFactorization: a simplicial LDLᵀ factorization P H Pᵀ = L D Lᵀ by CHOLMOD of a
// SparseLinearSystem's H, with
//  * the symbolic analysis (ordering and pattern of L) done once and reused while the
//    system's block structure is unchanged (analysisCount() counts the analyses);
//  * a block-level fill-reducing ordering by CAMD, constrained by OrderingConstraints;
//  * rank-deficiency detection: a pivot d_k ≤ tolerance · H_kk names its variable;
//  * solves with any number of right-hand sides, allocation-free for one vector;
//  * selected inversion: the entries of Σ = H⁻¹ on the pattern of L by the Takahashi
//    recursion (Takahashi, Fagan & Chen 1973; as used for covariance recovery in iSAM,
//    Kaess & Dellaert 2009): for j = n−1 … 0, with S_j the rows below j in column j of L,
//      Σ_ij = −Σ_{k∈S_j} L_kj Σ_ik  (i ∈ S_j),    Σ_jj = 1/d_j − Σ_{k∈S_j} L_kj Σ_kj.
//    The pattern of L contains every pair of variables that share a factor, so this gives
//    every covariance block a leverage needs, at about the cost of the factorization.
// The simplicial form keeps L's columns explicit, which the recursion reads directly.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/key.h"
#include "imgiv/core/ordering_constraints.h"
#include "imgiv/core/sparse_linear_system.h"

namespace imgiv {

/// H is singular or nearly so; keys() names the variables whose pivots vanished.
class RankDeficiencyError : public std::runtime_error {
 public:
  RankDeficiencyError(const std::string& what, std::vector<Key> keys)
      : std::runtime_error(what), keys_(std::move(keys)) {}
  const std::vector<Key>& keys() const { return keys_; }

 private:
  std::vector<Key> keys_;
};

class CholmodFactorization {
 public:
  /// pivot_tolerance: a pivot d_k ≤ pivot_tolerance · H_kk (or not finite) is rank deficient.
  explicit CholmodFactorization(double pivot_tolerance = 1e-12);
  ~CholmodFactorization();
  CholmodFactorization(const CholmodFactorization&) = delete;
  CholmodFactorization& operator=(const CholmodFactorization&) = delete;

  /// Symbolic analysis of system's pattern. Always analyzes; see prepare().
  void analyze(const SparseLinearSystem& system, const OrderingConstraints& constraints = {});
  /// Analyzes only when the system's structure differs from the one last analyzed.
  /// Returns true when an analysis was done.
  bool prepare(const SparseLinearSystem& system, const OrderingConstraints& constraints = {});
  int analysisCount() const { return analysis_count_; }

  /// Numeric factorization of the system's H (values: H's upper-triangle entries in the
  /// system's layout; empty means system.hessianValues()). Throws RankDeficiencyError.
  void factorize(const SparseLinearSystem& system, const std::vector<double>& values = {});
  bool factorized() const { return factorized_; }

  /// x ← H⁻¹ x (x in the system's natural column order).
  void solveInPlace(Eigen::Ref<Eigen::VectorXd> x) const;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;

  /// Takahashi recursion over the pattern of L; needed by selectedInverse().
  void computeSelectedInverse();
  bool hasSelectedInverse() const { return selected_inverse_ready_; }
  /// True when (i, j) (natural columns) is in the pattern of L, i.e. Σ_ij is available.
  bool inPattern(int i, int j) const { return find(i, j) >= 0; }
  /// Σ_ij for natural columns i, j in the pattern; throws std::out_of_range otherwise.
  double selectedInverse(int i, int j) const;

  int dimension() const { return n_; }
  /// permutation()[k]: the natural column eliminated k-th.
  const std::vector<int>& permutation() const { return perm_; }
  /// Nonzeros of L (the unit diagonal included).
  long factorNonZeros() const;
  /// log det H = Σ log d_k.
  double logDeterminant() const;

 private:
  // Position of Σ/L entry (i, j) in the factor arrays, or -1; i, j natural columns.
  long find(int i, int j) const;
  void release();

  struct Cholmod;
  std::unique_ptr<Cholmod> cholmod_;
  double pivot_tolerance_;
  int n_ = 0;
  int analysis_count_ = 0;
  bool factorized_ = false;
  bool selected_inverse_ready_ = false;
  std::vector<int> perm_, inverse_perm_;
  // Structure of the analyzed system, to decide on reuse.
  std::vector<Key> analyzed_keys_;
  std::vector<int> analyzed_dims_;
  std::vector<std::vector<int>> analyzed_neighbors_;
  std::vector<int> analyzed_groups_;
  std::vector<double> selected_;            // Σ on the pattern of L
  mutable std::vector<double> work_;        // permuted right-hand side
};

}  // namespace imgiv
