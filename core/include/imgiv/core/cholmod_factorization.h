#pragma once
// CholmodFactorization: a simplicial LDLᵀ factorization P H Pᵀ = L D Lᵀ by CHOLMOD of a
// SparseLinearSystem's H, with
//  * the symbolic analysis (ordering and pattern of L) done once and reused while the
//    system's block shape is unchanged, whatever its keys (analysisCount() counts the analyses);
//  * a block-level fill-reducing ordering by CAMD, constrained by OrderingConstraints;
//  * rank-deficiency detection: a pivot d_k ≤ tolerance · H_kk names its variable;
//  * solves with any number of right-hand sides, allocation-free for one vector;
//  * read-only access to the factor's columns (factorColumns()), from which SelectedInverse
//    (selected_inverse.h) computes the entries of H⁻¹ on the pattern of L.
// The simplicial form keeps L's columns explicit, which the Takahashi recursion of the selected
// inverse reads directly.
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/cache_aligned.h"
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
  /// Analyzes only when the system's block shape differs from the one last analyzed: the
  /// number of blocks, their dimensions, their neighbours (in column order) and the ranks of
  /// their constraint groups. The keys are not compared: the analysis depends on the shape
  /// only, so a sliding window whose shape repeats with new keys (the newest state in, the
  /// oldest out) reuses it and gets exactly the ordering and pattern a new analysis would
  /// compute. Returns true when an analysis was done.
  bool prepare(const SparseLinearSystem& system, const OrderingConstraints& constraints = {});
  int analysisCount() const { return analysis_count_; }

  /// Numeric factorization of the system's H (values: H's upper-triangle entries in the
  /// system's layout; empty means system.hessianValues()). Throws RankDeficiencyError.
  /// Values equal to those of the present factor of the same system are not factorized again.
  void factorize(const SparseLinearSystem& system, const std::vector<double>& values = {});
  bool factorized() const { return factorized_; }

  /// x ← H⁻¹ x (x in the system's natural column order).
  void solveInPlace(Eigen::Ref<Eigen::VectorXd> x) const;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
  /// X ← H⁻¹ X for k right-hand sides stored interleaved: X[c + k·i] is entry i (natural
  /// column) of right-hand side c, i.e. a k × n column-major matrix whose column i holds
  /// unknown i of every right-hand side. Each right-hand side gets exactly the arithmetic of
  /// solveInPlace() (the same results), vectorized across the k of them, with one pass over L
  /// for all of them; rows of zeros are skipped in the forward substitution, so a sparse
  /// right-hand side (Aᵀu of a few rows) costs there only its elimination-tree paths.
  /// first_position > 0: only the unknowns eliminated at or after it (positions in the
  /// elimination order, see eliminationPosition()) are wanted; the back substitution
  /// x_j = z_j − Σ_{i>j} L_ij x_i stops there and the earlier unknowns are left undefined.
  void solveInterleavedInPlace(double* X, int k, int first_position = 0) const;

  int dimension() const { return n_; }
  /// permutation()[k]: the natural column eliminated k-th.
  const std::vector<int>& permutation() const { return perm_; }
  /// The position of a natural column in the elimination order (permutation()'s inverse).
  int eliminationPosition(int column) const { return inverse_perm_[column]; }
  /// eliminationPosition() of every natural column: inversePermutation()[c] is the position of
  /// column c in the elimination order.
  const std::vector<int>& inversePermutation() const { return inverse_perm_; }
  /// The dimensions of the analyzed system's variable blocks, in its (natural) block order.
  const std::vector<int>& analyzedBlockDims() const { return analyzed_dims_; }

  /// The numeric factor's columns in elimination order, CHOLMOD's simplicial LDLᵀ layout:
  /// column j holds nz[j] entries from p[j] on, rows i[p[j]] … (sorted, the first one j), values
  /// x[…] with D_jj in place of the unit diagonal. Valid until the next analyze() or
  /// factorize(); throws std::logic_error when not factorized.
  struct FactorColumns {
    int n = 0;
    const int* p = nullptr;
    const int* i = nullptr;
    const int* nz = nullptr;
    const double* x = nullptr;
    std::size_t nzmax = 0;
  };
  FactorColumns factorColumns() const;
  /// Counts the numeric factorizations done (a factorize() of values already factorized does
  /// not count): a reader of the factor, such as SelectedInverse, knows from it whether what it
  /// computed is of the present factor.
  long factorizationCount() const { return factorization_count_; }
  /// Nonzeros of L (the unit diagonal included).
  long factorNonZeros() const;
  /// log det H = Σ log d_k.
  double logDeterminant() const;

 private:
  void release();

  struct Cholmod;
  std::unique_ptr<Cholmod> cholmod_;
  double pivot_tolerance_;
  int n_ = 0;
  int analysis_count_ = 0;
  bool factorized_ = false;
  std::vector<int> perm_, inverse_perm_;
  // Block shape of the analyzed system, to decide on reuse (prepare()).
  std::vector<int> analyzed_dims_;
  std::vector<int> analyzed_neighbor_pointers_, analyzed_neighbors_;
  std::vector<int> analyzed_group_ranks_;
  // What the present factor is of (factorize() skips the same values of the same system).
  const SparseLinearSystem* factorized_system_ = nullptr;
  int factorized_analysis_ = -1;
  std::vector<double> factorized_values_;
  // The upper triangle of P H Pᵀ that CHOLMOD factors (natural order), and the position there
  // of each entry of the system's upper triangle.
  std::vector<int> permuted_col_ptr_, permuted_row_idx_, permuted_pos_;
  std::vector<double> permuted_values_;
  mutable std::vector<double> work_;  // permuted right-hand side
  // Permuted interleaved right-hand sides, on cache lines for the vector kernels (cache_aligned.h).
  mutable CacheAlignedVector<double> panel_;
  long factorization_count_ = 0;
};

}  // namespace imgiv
