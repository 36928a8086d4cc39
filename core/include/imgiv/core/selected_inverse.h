#pragma once
// SelectedInverse: the entries of Σ = H⁻¹ on the pattern of L, from a CholmodFactorization's
// factor P H Pᵀ = L D Lᵀ, by the Takahashi recursion (Takahashi, Fagan & Chen 1973; as used for
// covariance recovery in iSAM, Kaess & Dellaert 2009): for j = n−1 … 0, with S_j the rows below
// j in column j of L,
//   Σ_ij = −Σ_{k∈S_j} L_kj Σ_ik  (i ∈ S_j),    Σ_jj = 1/d_j − Σ_{k∈S_j} L_kj Σ_kj.
// The pattern of L contains every pair of variables that share a factor, so this gives every
// covariance block a leverage needs, at about the cost of the factorization.
// It runs by runs of columns that share their rows below the run (supernodes, and runs of
// scalar variables seen by the same blocks, such as inverse depths): the block form of the same
// recursion, with one gather of Σ over those rows and one matrix product per run. The runs and
// their gathers are worked out once per analysis (and first position) and replayed by the next
// compute() of another factor with the same analysis: keep one SelectedInverse beside its
// factorization (NonlinearOptimizer does) rather than one per use.
//
// What is read from it (selected_inverse_reads.cpp): entries, the joint Σ of a factor's blocks,
// the row forms a_rᵀ Σ_ff a_r of a factor's rows (leverages), the factor's block A_F Σ_FF A_Fᵀ
// of the hat matrix, and Σ x on a few variable blocks. Marginals (marginals.h) is the door
// through which the integrity layer uses them.
//
// Variables are the natural blocks of the analyzed system (CholmodFactorization::
// analyzedBlockDims(): block b has columns [offset_b, offset_b + dim_b), the offsets the sums of
// the dimensions before it, as SparseLinearSystem lays them out).
#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "imgiv/core/cache_aligned.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/sparse_linear_system.h"

namespace imgiv {

class SelectedInverse {
 public:
  /// Reads the factor of `factorization`, which must outlive this object.
  explicit SelectedInverse(const CholmodFactorization& factorization);
  SelectedInverse(const SelectedInverse&) = delete;
  SelectedInverse& operator=(const SelectedInverse&) = delete;

  const CholmodFactorization& factorization() const { return factorization_; }

  /// The recursion over the pattern of L of the present factor, from the last eliminated
  /// column down to first_position (a position in the elimination order): with a constrained
  /// ordering that puts the newest state last, the newest state's covariance costs only the
  /// recursion over its own columns. Throws std::logic_error when the factorization is not
  /// factorized.
  void compute(int first_position = 0);
  /// True when compute() ran on the factor the factorization holds now.
  bool ready() const;
  /// The first elimination position the last compute() covered.
  int from() const { return from_; }
  /// How the last compute() went through the columns below the dense trailing block: in nested
  /// runs (supernodes), in runs of independent columns, or one by one.
  struct Stats {
    int dense_columns = 0, nested_columns = 0, independent_columns = 0, scalar_columns = 0;
  };
  const Stats& stats() const { return stats_; }

  /// True when (i, j) (natural columns) is in the pattern of L, i.e. Σ_ij can be computed.
  bool inPattern(int i, int j) const { return find(i, j) >= 0; }
  /// Σ_ij for natural columns i, j in the pattern and the computed part; throws
  /// std::out_of_range otherwise and std::logic_error when not ready().
  double entry(int i, int j) const;
  /// The joint Σ of `count` natural variable blocks (a factor's blocks: every pair lies in the
  /// pattern of L): its lower triangle (diagonal included), d × d column-major into out with
  /// leading dimension d = the sum of their dimensions, blocks in the order given; the strict
  /// upper triangle is not written. The entries are read in place through a block-pair table
  /// built once per analysis. Throws std::out_of_range when a pair is outside the computed
  /// pattern.
  void jointBlock(const int* blocks, int count, double* out) const;
  /// For the m rows of a factor's stacked Jacobian A_F = [A_1 … A_count] (as in rowForms),
  /// out = A_F Σ_FF A_Fᵀ: m × m, column-major, both triangles (the part of the hat matrix
  /// within the factor; its diagonal is the rows' leverages). Throws as jointBlock().
  void factorGram(const int* blocks, int count, const double* const* A, int m, double* out) const;
  /// For the m rows of a factor's stacked Jacobian [A_1 … A_count] over natural variable
  /// blocks (A[a]: m × dim(blocks[a]), column-major), out[r] = a_rᵀ Σ_ff a_r with Σ_ff their
  /// joint Σ, read in place (no gather): the leverages of the factor's rows. Throws as
  /// jointBlock().
  void rowForms(const int* blocks, int count, const double* const* A, int m, double* out) const;
  /// rowForms() of every valid factor of system (the system analyzed and factorized by the
  /// factorization): h[r] = a_rᵀ Σ_ff a_r for each of its rows r; the rows of invalid factors
  /// are not written. The factors' blocks in elimination order and their pair starts are worked
  /// out once per analysis and system, and kept while the system's factors have the blocks they
  /// were worked out for. Same results as the per-factor calls. Throws std::invalid_argument for
  /// a system of another shape, otherwise as jointBlock().
  void factorRowForms(const SparseLinearSystem& system, double* h) const;
  /// Whether Σ between natural variable blocks a and b is available: a == b or the pair lies in
  /// the pattern of L, and both lie in the computed part (false when not ready()).
  bool hasBlockPair(int a, int b) const;
  /// y_b += Σ_ba x_a for every block b of `to` and every block a of `from` (natural variable
  /// blocks, no repeats within a list; every pair available, see above), Σ read in place:
  /// H⁻¹ x for an x supported on `from`, on the entries of `to`, without a solve. x and y in
  /// natural column order (dimension() entries); they must not overlap. Throws
  /// std::out_of_range when a pair is not available.
  void multiply(std::span<const int> from, std::span<const int> to, const double* x, double* y) const;

 private:
  // Position of Σ/L entry (i, j) in the factor arrays, or -1; i, j natural columns.
  long find(int i, int j) const;
  void requireReady() const;
  // The block partition of the analyzed system and the block structure of L's columns, built
  // once per analysis.
  void ensureBlockStructure() const;
  int blockPairStart(int col_block, int row_block) const {
    if (!block_pair_table_.empty())
      return block_pair_table_[static_cast<std::size_t>(col_block) * block_dim_.size() + row_block];
    const auto& rows = block_rows_[col_block];
    auto it = std::lower_bound(rows.begin(), rows.end(), std::make_pair(row_block, -1));
    return (it != rows.end() && it->first == row_block) ? it->second : -1;
  }
  // Σ on the dense trailing columns [t, t + nT) of L (every entry of their lower part present).
  void denseTrailingInverse(int t, int nT);
  // Σ_RJ (nR × nJ) and Σ_JJ (nJ × nJ, both triangles) of the nested run of columns
  // [j0, j0 + nJ) with nR rows R below it, from W = Σ_RR L_RJ and L_RJ (nR × nJ each).
  void nestedRunInverse(int j0, int nJ, int nR, const double* W, const double* lrj, double* srj, double* sjj);
  // Steps of the recursion: a scalar column, or a run of columns sharing their rows below the
  // run, R (see compute()). runStart: the first column of the run ending at j. The steps depend
  // on the analysis (and the first position) only: the first compute() of an analysis records
  // them in plan_, with the copies that gather each run's Σ_RR, and the next ones with the same
  // first position replay them.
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
  void scalarColumn(int j);
  int runStart(int j, int first_position, bool* independent) const;
  // R of the run and the copies that gather Σ_RR (appended to copies); false when R is not made
  // of whole variable blocks, and the caller goes scalar.
  bool planRun(int j0, int nJ, bool independent, int* nR, std::vector<GatherCopy>& copies);
  void runStep(const InverseStep& step);
  // Sorts `count` blocks by elimination position into order/position/dims and fills
  // start[b · count + a] (b after a); throws std::out_of_range as jointBlock().
  void sortFormBlocks(const int* blocks, int count, int* order, int* position, int* dims, int* start) const;

  const CholmodFactorization& factorization_;
  // The factor compute() ran on (CholmodFactorization::factorizationCount()); -1: none.
  long computed_factorization_ = -1;
  int from_ = 0;
  Stats stats_;
  // The buffers the vector kernels stream through are on cache lines (cache_aligned.h).
  CacheAlignedVector<double> selected_;  // Σ on the pattern of L
  // A nested run's U = L_JJ⁻¹ row-major and column-major, scratch, Σ_RJ, Σ_JJ, M; the dense
  // trailing block's Σ_TT.
  CacheAlignedVector<double> run_u_, run_ut_, run_scratch_, run_sigma_rj_, run_sigma_jj_, run_m_, dense_sigma_;
  // Natural block partition of the analyzed system, and for each block pair (r, c) with r
  // eliminated after c, the index in the first column of c where r's rows start; of the
  // analysis structure_analysis_.
  mutable int structure_analysis_ = -1;
  mutable std::vector<int> block_offset_, block_dim_, column_block_;
  mutable std::vector<std::vector<std::pair<int, int>>> block_rows_;  // per block column c
  mutable std::vector<int> block_pair_table_;  // nb × nb start indices, when nb is small
  InversePlan plan_;
  struct Segment {
    int index, block, position;
  };
  std::vector<Segment> segments_;
  CacheAlignedVector<double> srr_, lcol_, w_, lrj_, srj_, jj_, lrt_, jj_product_;
  mutable CacheAlignedVector<double> form_work_;  // scratch of rowForms
  mutable std::vector<int> form_order_, form_position_, form_dims_, form_start_;
  mutable std::vector<const double*> form_A_;
  mutable CacheAlignedVector<double> gram_sigma_, gram_a_, gram_at_, gram_t_;  // scratch of factorGram
  // What rowForms works out per call, for every factor of a system at once (factorRowForms):
  // factor i's blocks in elimination order (order: indices into its keys; position, dims) at
  // the factor's own range of factor_blocks, [factor_block_begin[i], factor_block_begin[i + 1]),
  // its pair starts at [start_begin[i], …).
  struct RowFormPlan {
    const SparseLinearSystem* system = nullptr;
    int analysis = -1;
    std::vector<int> factor_blocks, factor_block_begin;  // the system's, as planned for
    std::vector<int> order, position, dims, start_begin, start;
  };
  mutable RowFormPlan form_plan_;
};

}  // namespace imgiv
