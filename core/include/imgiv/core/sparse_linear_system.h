#pragma once
// SparseLinearSystem: the Gauss-Newton system of a set of factors, H δ = −g with H = AᵀA,
// g = Aᵀb, A the whitened (and robustly reweighted) Jacobian and b the whitened error.
// The block structure (which variable blocks meet in a factor) is computed once; each
// linearize() refills the numeric values of H's upper triangle, held in compressed-column
// form ready for CHOLMOD, block by block and without allocation.
//
// Columns are tangent-space coordinates: block b (a key) occupies columns
// [blockOffset(b), blockOffset(b) + blockDim(b)). Rows are the factors' rows, factor after
// factor in the order of the handles given, each factor's rows in its own order.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/row_info.h"
#include "imgiv/core/values.h"

namespace imgiv {

class SparseLinearSystem {
 public:
  /// The system of the present factors of graph (or of the given handles), over the keys
  /// they reference; dimensions are read from values.
  SparseLinearSystem(const FactorGraph& graph, const Values& values);
  SparseLinearSystem(const FactorGraph& graph, const Values& values,
                     std::vector<FactorHandle> handles);

  /// Takes over the per-factor storage of the linearization (the Jacobian blocks) of an earlier
  /// system for the factors of the same handles (both handle lists ascending, as
  /// FactorGraph::handles() gives them; otherwise nothing is taken), so that linearize()
  /// allocates only for the new factors: a sliding window keeps most of its factors from one
  /// system to the next. The linearizations come along with the stamps they were computed at,
  /// so that linearize() keeps those of the factors that did not move. Call it before
  /// linearize(); previous keeps its structure but none of its linearizations (linearize it
  /// again before reading them).
  void reuseStorageOf(SparseLinearSystem& previous);

  /// Linearize the factors at values and refill H, g and the cost. A factor whose stamp and
  /// whose variables' stamps (revision.h) are those its stored linearization was computed at
  /// keeps it (the same numbers, not evaluated again); every other factor is evaluated.
  /// Factors that cannot be evaluated contribute nothing; their handles are listed by
  /// invalidFactors().
  void linearize(const Values& values);
  /// How many factors the last linearize() evaluated (the others kept their linearization).
  int lastEvaluatedCount() const { return evaluated_; }
  /// The next linearize() evaluates every factor: for a benchmark that times linearizations at
  /// the same values, or after changing a factor that does not call markModified().
  void forgetLinearizations();

  // --- structure ---
  int dimension() const { return dimension_; }
  int rows() const { return rows_; }
  int numBlocks() const { return static_cast<int>(keys_.size()); }
  const std::vector<Key>& keys() const { return keys_; }
  int blockIndex(Key key) const;  // throws std::out_of_range for a key not in the system
  int blockOffset(int block) const { return block_offset_[block]; }
  int blockDim(int block) const { return block_dim_[block]; }
  /// Block of a scalar column.
  int blockOfColumn(int column) const { return column_block_[column]; }
  /// The blocks that block b shares a factor with (itself excluded), sorted.
  std::span<const int> blockNeighbors(int b) const {
    return {neighbors_.data() + neighbor_begin_[b], static_cast<std::size_t>(neighbor_begin_[b + 1] - neighbor_begin_[b])};
  }
  /// The same for all blocks as a compressed adjacency: the neighbours of block b are
  /// neighborIndices()[neighborPointers()[b] … neighborPointers()[b + 1]).
  const std::vector<int>& neighborPointers() const { return neighbor_begin_; }
  const std::vector<int>& neighborIndices() const { return neighbors_; }
  /// True when both systems have the same keys, dimensions and block pattern.
  bool sameStructure(const SparseLinearSystem& other) const;

  const std::vector<FactorHandle>& factorHandles() const { return handles_; }
  /// Blocks of the i-th factor's keys, in the order of its keys.
  std::span<const int> factorBlocks(int i) const {
    return {factor_blocks_.data() + factor_block_begin_[i],
            static_cast<std::size_t>(factor_block_begin_[i + 1] - factor_block_begin_[i])};
  }
  /// factorBlocks(i) of every factor, concatenated: factor i's at [factorBlockBegin()[i],
  /// factorBlockBegin()[i + 1]).
  const std::vector<int>& concatenatedFactorBlocks() const { return factor_blocks_; }
  const std::vector<int>& factorBlockBegin() const { return factor_block_begin_; }
  /// First row of the i-th factor (in factorHandles() order).
  int factorRowOffset(int i) const { return factor_row_offset_[i]; }
  const std::vector<RowInfo>& rowInfo() const { return row_info_; }

  // --- numeric values after linearize() ---
  /// H's upper triangle in compressed-column form (sorted rows, diagonal last in a column).
  const std::vector<int>& columnPointers() const { return col_ptr_; }
  const std::vector<int>& rowIndices() const { return row_idx_; }
  const std::vector<double>& hessianValues() const { return hessian_; }
  /// Positions in hessianValues() of the diagonal entries, per column.
  const std::vector<int>& diagonalPositions() const { return diag_pos_; }
  /// g = Aᵀ b.
  const Eigen::VectorXd& gradient() const { return gradient_; }
  /// ½ Σ ρ(|whitened error|²) at the linearization point (valid factors only).
  double cost() const { return cost_; }
  const LinearizedFactor& linearizedFactor(int i) const { return linearized_[i]; }
  const std::vector<FactorHandle>& invalidFactors() const { return invalid_; }
  const FactorGraph& graph() const { return *graph_; }

  /// A x (whitened Jacobian times a tangent vector): one entry per row.
  Eigen::VectorXd applyJacobian(const Eigen::VectorXd& x) const;
  /// A X for the k columns of X (dimension() × k) in one pass over the factors: rows() × k.
  /// The q hat rows G H⁻¹ Aᵀ are (A H⁻¹ Gᵀ)ᵀ, one such product instead of q.
  Eigen::MatrixXd applyJacobianToColumns(const Eigen::MatrixXd& X) const;
  /// Y += A_i X on factor i's rows for k interleaved columns: X is k × dimension() column-major
  /// (unknown c of column j at X[j + k c]) and Y the factor's rows likewise (row r at
  /// Y[j + k r]); each entry gets the products in applyJacobian()'s order. Invalid factors add
  /// nothing. The kernel of applyJacobianToColumns, for callers holding their own columns.
  void addFactorJacobianTimesInterleaved(int factor, const double* X, int k, double* Y) const;
  /// Aᵀ y.
  Eigen::VectorXd applyJacobianTranspose(const Eigen::VectorXd& y) const;
  /// b, the whitened error of every row (0 for invalid factors).
  Eigen::VectorXd whitenedErrors() const;

  /// Dense A and H, for tests and small problems.
  Eigen::MatrixXd denseJacobian() const;
  Eigen::MatrixXd denseHessian() const;

 private:
  void build(const Values& values);
  /// Adds the i-th factor's linearization to H and g.
  void accumulate(std::size_t i, const LinearizedFactor& lin);
  // The i-th factor's blocks, and for every ordered key pair (a, b) with block[a] ≤ block[b]
  // the position in a column of block[b] where the rows of block[a] start (index a · n + b,
  // −1 when block[a] > block[b]).
  struct FactorLayout {
    std::span<const int> blocks;
    std::span<const int> pair_offsets;
  };
  FactorLayout layout(std::size_t i) const;
  /// accumulate() of a small factor (m rows; M > 0: m fixed at compile time).
  template <int M>
  void accumulateSmall(const FactorLayout& layout, const LinearizedFactor& lin, int m);

  const FactorGraph* graph_;
  std::vector<FactorHandle> handles_;
  std::vector<Key> keys_;
  std::vector<int> block_offset_, block_dim_, column_block_;
  std::vector<int> neighbor_begin_, neighbors_;  // block adjacency, compressed
  int dimension_ = 0;
  int rows_ = 0;

  // Per factor i: its blocks factor_blocks_[factor_block_begin_[i] …], its pair offsets
  // pair_offsets_[pair_offset_begin_[i] …] (FactorLayout).
  std::vector<int> factor_block_begin_, factor_blocks_, pair_offset_begin_, pair_offsets_;
  std::vector<int> factor_row_offset_;
  std::vector<RowInfo> row_info_;

  std::vector<int> col_ptr_, row_idx_, diag_pos_;
  std::vector<double> hessian_;
  Eigen::VectorXd gradient_;
  double cost_ = 0.0;
  std::vector<LinearizedFactor> linearized_;
  std::vector<Revision> block_revision_;  // per block, the stamp of its variable at the last linearize()
  int evaluated_ = 0;
  std::vector<FactorHandle> invalid_;
  // Scratch of accumulate(): the factor's stacked Jacobian, its Gram matrix and Āᵀb.
  std::vector<int> local_offset_;
  std::vector<double> stacked_, gram_;
};

}  // namespace imgiv
