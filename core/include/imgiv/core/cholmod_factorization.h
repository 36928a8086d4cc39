#pragma once
// CholmodFactorization: a simplicial LDLᵀ factorization P H Pᵀ = L D Lᵀ by CHOLMOD of a
// SparseLinearSystem's H, with
//  * the symbolic analysis (ordering and pattern of L) done once and reused while the
//    system's block shape is unchanged, whatever its keys (analysisCount() counts the analyses);
//  * a block-level fill-reducing ordering by CAMD, constrained by OrderingConstraints;
//  * rank-deficiency detection: a pivot d_k ≤ tolerance · H_kk names its variable;
//  * solves with any number of right-hand sides, allocation-free for one vector;
//  * selected inversion: the entries of Σ = H⁻¹ on the pattern of L by the Takahashi
//    recursion (Takahashi, Fagan & Chen 1973; as used for covariance recovery in iSAM,
//    Kaess & Dellaert 2009): for j = n−1 … 0, with S_j the rows below j in column j of L,
//      Σ_ij = −Σ_{k∈S_j} L_kj Σ_ik  (i ∈ S_j),    Σ_jj = 1/d_j − Σ_{k∈S_j} L_kj Σ_kj.
//    The pattern of L contains every pair of variables that share a factor, so this gives
//    every covariance block a leverage needs, at about the cost of the factorization.
// The simplicial form keeps L's columns explicit, which the recursion reads directly. It runs
// by runs of columns that share their rows below the run (supernodes, and runs of scalar
// variables seen by the same blocks, such as inverse depths): the block form of the same
// recursion, with one gather of Σ over those rows and one matrix product per run.
#include <algorithm>
#include <memory>
#include <stdexcept>
#include <span>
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

  /// Takahashi recursion over the pattern of L; needed by selectedInverse(). The recursion
  /// runs from the last eliminated column down to first_position (a position in the
  /// elimination order): with a constrained ordering that puts the newest state last, the
  /// newest state's covariance costs only the recursion over its own columns.
  void computeSelectedInverse(int first_position = 0);
  /// How the last computeSelectedInverse() went through the columns below the dense trailing
  /// block: in nested runs (supernodes), in runs of independent columns, or one by one.
  struct SelectedInverseStats {
    int dense_columns = 0, nested_columns = 0, independent_columns = 0, scalar_columns = 0;
  };
  const SelectedInverseStats& selectedInverseStats() const { return selected_stats_; }
  /// The first elimination position the last computeSelectedInverse() covered.
  int selectedInverseFrom() const { return selected_from_; }
  bool hasSelectedInverse() const { return selected_inverse_ready_; }
  /// True when (i, j) (natural columns) is in the pattern of L, i.e. Σ_ij is available.
  bool inPattern(int i, int j) const { return find(i, j) >= 0; }
  /// Σ_ij for natural columns i, j in the pattern; throws std::out_of_range otherwise.
  double selectedInverse(int i, int j) const;
  /// The joint Σ of `count` natural variable blocks of the analyzed system (a factor's blocks:
  /// every pair lies in the pattern of L): its lower triangle (diagonal included), d × d
  /// column-major into out with leading dimension d = the sum of their dimensions, blocks in
  /// the order given; the strict upper triangle is not written. One call per factor, the
  /// entries read in place from the selected inverse through a block-pair table built once per
  /// analysis. Throws std::out_of_range when a pair is outside the computed pattern.
  void selectedInverseJointBlock(const int* blocks, int count, double* out) const;
  /// For the m rows of a factor's stacked Jacobian A_F = [A_1 … A_count] (as in
  /// selectedInverseRowForms), out = A_F Σ_FF A_Fᵀ: m × m, column-major, both triangles (the
  /// part of the hat matrix within the factor; its diagonal is the rows' leverages). Throws
  /// std::out_of_range as selectedInverseJointBlock().
  void selectedInverseFactorGram(const int* blocks, int count, const double* const* A, int m, double* out) const;
  /// For the m rows of a factor's stacked Jacobian [A_1 … A_count] over natural variable
  /// blocks (A[a]: m × dim(blocks[a]), column-major), out[r] = a_rᵀ Σ_ff a_r with Σ_ff their
  /// joint selected inverse, read in place (no gather): the leverages of the factor's rows.
  /// Throws std::out_of_range as selectedInverseJointBlock().
  void selectedInverseRowForms(const int* blocks, int count, const double* const* A, int m, double* out) const;
  /// selectedInverseRowForms() of every valid factor of system (the system analyzed and
  /// factorized here): h[r] = a_rᵀ Σ_ff a_r for each of its rows r; the rows of invalid factors
  /// are not written. The factors' blocks in elimination order and their pair starts are worked
  /// out once per analysis and system, not once per factor and call; they are kept while the
  /// system's factors have the blocks they were worked out for. Same results as the per-factor
  /// calls. Throws std::out_of_range as selectedInverseJointBlock().
  void factorRowForms(const SparseLinearSystem& system, double* h) const;
  /// Whether Σ between natural variable blocks a and b is available from the selected inverse:
  /// a == b or the pair lies in the pattern of L, and both lie in the computed part.
  bool selectedInverseHasBlockPair(int a, int b) const;
  /// y_b += Σ_ba x_a for every block b of `to` and every block a of `from` (natural variable
  /// blocks, no repeats within a list; every pair available, see above), Σ read in place:
  /// H⁻¹ x for an x supported on `from`, on the entries of `to`, without a solve. x and y in
  /// natural column order (dimension() entries); they must not overlap. Throws
  /// std::out_of_range when a pair is not available.
  void selectedInverseMultiply(std::span<const int> from, std::span<const int> to, const double* x, double* y) const;

  int dimension() const { return n_; }
  /// permutation()[k]: the natural column eliminated k-th.
  const std::vector<int>& permutation() const { return perm_; }
  /// The position of a natural column in the elimination order (permutation()'s inverse).
  int eliminationPosition(int column) const { return inverse_perm_[column]; }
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
  int selected_from_ = 0;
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
  // The buffers the vector kernels stream through are on cache lines (cache_aligned.h).
  CacheAlignedVector<double> selected_;       // Σ on the pattern of L
  mutable std::vector<double> work_;          // permuted right-hand side
  mutable CacheAlignedVector<double> panel_;  // permuted interleaved right-hand sides
  // A nested run's U = L_JJ⁻¹ row-major and column-major, scratch, Σ_RJ, Σ_JJ, M; the dense
  // trailing block's Σ_TT.
  CacheAlignedVector<double> run_u_, run_ut_, run_scratch_, run_sigma_rj_, run_sigma_jj_, run_m_, dense_sigma_;
  // Natural block partition of the analyzed system, and for each block pair (r, c) with r
  // eliminated after c, the index in the first column of c where r's rows start.
  std::vector<int> block_offset_, block_dim_, column_block_;
  mutable std::vector<std::vector<std::pair<int, int>>> block_rows_;  // per block column c
  mutable std::vector<int> block_pair_table_;  // nb × nb start indices, when nb is small
  mutable bool block_rows_ready_ = false;
  void buildBlockRows() const;
  // Σ on the dense trailing columns [t, t + nT) of L (every entry of their lower part present).
  void denseTrailingInverse(int t, int nT);
  // Σ_RJ (nR × nJ) and Σ_JJ (nJ × nJ, both triangles) of the nested run of columns
  // [j0, j0 + nJ) with nR rows R below it, from W = Σ_RR L_RJ and L_RJ (nR × nJ each).
  void nestedRunInverse(int j0, int nJ, int nR, const double* W, const double* lrj, double* srj, double* sjj);
  int blockPairStart(int col_block, int row_block) const {
    if (!block_pair_table_.empty())
      return block_pair_table_[static_cast<std::size_t>(col_block) * block_dim_.size() + row_block];
    const auto& rows = block_rows_[col_block];
    auto it = std::lower_bound(rows.begin(), rows.end(), std::make_pair(row_block, -1));
    return (it != rows.end() && it->first == row_block) ? it->second : -1;
  }
  // Steps of the selected inversion: a scalar column, or a run of columns sharing their rows
  // below the run, R (see computeSelectedInverse). runStart: the first column of the run ending
  // at j. The steps depend on the analysis (and the first position) only: the first
  // computeSelectedInverse of an analysis records them in inverse_plan_, with the copies that
  // gather each run's Σ_RR, and the next ones with the same first position replay them.
  struct GatherCopy {
    int src;      // length entries of a column of Σ, from selected_[src]
    int dst_col;  // to srr_[dst_col …] (down a column of Σ_RR)
    int dst_row;  // and to srr_[dst_row + t · nR] (along a row: the other triangle)
    int length;
  };
  struct InverseStep {
    int j0, nJ, nR;  // columns j0 … j0 + nJ − 1; the rows of R (runs)
    int kind;        // 0: a scalar column (nJ = 1), 1: a nested run, 2: an independent run
    std::size_t copy_begin, copy_end;
  };
  struct InversePlan {
    int analysis = -1, first_position = -1;
    std::vector<InverseStep> steps;
    std::vector<GatherCopy> copies;
  };
  InversePlan inverse_plan_;
  void selectedInverseScalarColumn(int j);
  int runStart(int j, int first_position, bool* independent) const;
  // R of the run and the copies that gather Σ_RR (appended to copies); false when R is not made
  // of whole variable blocks, and the caller goes scalar.
  bool planRun(int j0, int nJ, bool independent, int* nR, std::vector<GatherCopy>& copies);
  void runStep(const InverseStep& step);
  struct Segment {
    int index, block, position;
  };
  std::vector<Segment> segments_;
  CacheAlignedVector<double> srr_, lcol_, w_, lrj_, srj_, jj_, lrt_, jj_product_;
  mutable CacheAlignedVector<double> form_work_;  // scratch of selectedInverseRowForms
  mutable std::vector<int> form_order_, form_position_, form_dims_, form_start_;
  mutable std::vector<const double*> form_A_;
  mutable CacheAlignedVector<double> gram_sigma_, gram_a_, gram_at_, gram_t_;  // scratch of selectedInverseFactorGram
  // What selectedInverseRowForms works out per call, for every factor of a system at once
  // (factorRowForms): factor i's blocks in elimination order (order: indices into its keys;
  // position, dims) at the factor's own range of factor_blocks, [factor_block_begin[i],
  // factor_block_begin[i + 1]), its pair starts at [start_begin[i], …).
  struct RowFormPlan {
    const SparseLinearSystem* system = nullptr;
    int analysis = -1;
    std::vector<int> factor_blocks, factor_block_begin;  // the system's, as planned for
    std::vector<int> order, position, dims, start_begin, start;
  };
  mutable RowFormPlan form_plan_;
  // Sorts `count` blocks by elimination position into order/position/dims and fills
  // start[b · count + a] (b after a); throws std::out_of_range as selectedInverseJointBlock().
  void sortFormBlocks(const int* blocks, int count, int* order, int* position, int* dims, int* start) const;
  SelectedInverseStats selected_stats_;
};

}  // namespace imgiv
