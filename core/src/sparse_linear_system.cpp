#include "imgiv/core/sparse_linear_system.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "interleaved_kernels.h"

namespace imgiv {

SparseLinearSystem::SparseLinearSystem(const FactorGraph& graph, const Values& values)
    : SparseLinearSystem(graph, values, graph.handles()) {}

SparseLinearSystem::SparseLinearSystem(const FactorGraph& graph, const Values& values,
                                       std::vector<FactorHandle> handles)
    : graph_(&graph), handles_(std::move(handles)) {
  build(values);
}

void SparseLinearSystem::build(const Values& values) {
  // Everything is held in flat arrays with start indices (compressed rows): a vector per factor
  // and per block made a fresh system cost ~6000 allocations, a third of building it.
  const std::size_t nf = handles_.size();
  std::vector<const Factor*> factors;
  factors.reserve(nf);
  for (FactorHandle h : handles_) factors.push_back(graph_->at(h).get());
  // Blocks: every key a factor references, in increasing key order (distinct keys first
  // through the hash map, then only those sorted: the factors list each state many times).
  std::unordered_map<Key, int> index;
  index.reserve(2 * values.size() + 16);
  std::size_t total_keys = 0;
  for (const Factor* f : factors) {
    total_keys += f->keys().size();
    for (Key k : f->keys())
      if (index.try_emplace(k, -1).second) keys_.push_back(k);  // emplace makes a node even for a key it has
  }
  std::sort(keys_.begin(), keys_.end());
  const int nb = numBlocks();
  block_dim_.reserve(nb);
  block_offset_.reserve(nb);
  for (int b = 0; b < nb; ++b) {
    if (!values.exists(keys_[b]))
      throw std::invalid_argument("SparseLinearSystem: a factor references " +
                                  keyToString(keys_[b]) + ", which has no value");
    index[keys_[b]] = b;
    block_dim_.push_back(values.dim(keys_[b]));
    block_offset_.push_back(dimension_);
    dimension_ += block_dim_.back();
  }
  column_block_.reserve(dimension_);
  for (int b = 0; b < nb; ++b) column_block_.insert(column_block_.end(), block_dim_[b], b);

  // The blocks of each factor, its rows, and how many factors touch each block.
  factor_block_begin_.assign(nf + 1, 0);
  factor_blocks_.resize(total_keys);
  factor_row_offset_.reserve(nf);
  std::vector<int> stamp(nb, -1), touch_begin(nb + 1, 0);
  int total_pairs = 0, total_rows = 0;
  for (std::size_t i = 0; i < nf; ++i) total_rows += factors[i]->dim();
  row_info_.reserve(total_rows);
  for (std::size_t i = 0; i < nf; ++i) {
    const Factor& f = *factors[i];
    const int begin = factor_block_begin_[i];
    const int n = static_cast<int>(f.keys().size());
    for (int a = 0; a < n; ++a) {
      const int blk = index.at(f.keys()[a]);
      if (stamp[blk] == static_cast<int>(i))
        throw std::invalid_argument("SparseLinearSystem: a factor lists a key twice");
      stamp[blk] = static_cast<int>(i);
      factor_blocks_[begin + a] = blk;
      ++touch_begin[blk + 1];
    }
    factor_block_begin_[i + 1] = begin + n;
    total_pairs += n * n;
    factor_row_offset_.push_back(rows_);
    for (int r = 0; r < f.dim(); ++r) row_info_.push_back(f.row(r));
    rows_ += f.dim();
  }
  // The factors touching each block, as (factor, position of the block among its keys).
  for (int b = 0; b < nb; ++b) touch_begin[b + 1] += touch_begin[b];
  std::vector<std::pair<int, int>> touching(total_keys);
  {
    std::vector<int> cursor(touch_begin.begin(), touch_begin.end() - 1);
    for (std::size_t i = 0; i < nf; ++i)
      for (int a = factor_block_begin_[i]; a < factor_block_begin_[i + 1]; ++a)
        touching[cursor[factor_blocks_[a]]++] = {static_cast<int>(i), a - factor_block_begin_[i]};
  }
  // Block adjacency: each neighbour once (marked), in the order found; then the lists in
  // increasing block order by one transposition (the adjacency is symmetric: appending c to the
  // list of each of its neighbours, c = 0, 1, …, writes every list sorted), instead of a sort
  // per block (the yaw and the shared clock and atmosphere blocks are in hundreds of factors).
  std::vector<int> found_begin(nb + 1, 0), found;
  found.reserve(static_cast<std::size_t>(total_pairs));
  std::fill(stamp.begin(), stamp.end(), -1);
  for (int c = 0; c < nb; ++c) {
    stamp[c] = c;
    for (int t = touch_begin[c]; t < touch_begin[c + 1]; ++t) {
      const int i = touching[t].first;
      for (int a = factor_block_begin_[i]; a < factor_block_begin_[i + 1]; ++a) {
        const int blk = factor_blocks_[a];
        if (stamp[blk] != c) {
          stamp[blk] = c;
          found.push_back(blk);
        }
      }
    }
    found_begin[c + 1] = static_cast<int>(found.size());
  }
  neighbor_begin_.assign(found_begin.begin(), found_begin.end());  // the same degrees
  neighbors_.resize(found.size());
  {
    std::vector<int> cursor(neighbor_begin_.begin(), neighbor_begin_.end() - 1);
    for (int c = 0; c < nb; ++c)
      for (int q = found_begin[c]; q < found_begin[c + 1]; ++q) neighbors_[cursor[found[q]]++] = c;
  }

  // Column pattern of the upper triangle: in a column of block c, the rows of each neighbour
  // r < c (in increasing r), then the diagonal block's rows up to the diagonal. upper[u] for
  // u in [upper_begin[c], upper_begin[c + 1]) holds (r, the offset of r's rows in the column).
  std::vector<int> upper_begin(nb + 1, 0);
  std::vector<std::pair<int, int>> upper;
  upper.reserve(neighbors_.size() / 2 + nb);
  col_ptr_.assign(dimension_ + 1, 0);
  for (int c = 0; c < nb; ++c) {
    int offset = 0;
    for (int q = neighbor_begin_[c]; q < neighbor_begin_[c + 1]; ++q) {
      const int r = neighbors_[q];
      if (r >= c) break;
      upper.emplace_back(r, offset);
      offset += block_dim_[r];
    }
    upper.emplace_back(c, offset);  // the diagonal block
    upper_begin[c + 1] = static_cast<int>(upper.size());
    for (int jj = 0; jj < block_dim_[c]; ++jj) {
      const int j = block_offset_[c] + jj;
      col_ptr_[j + 1] = col_ptr_[j] + offset + jj + 1;
    }
  }
  row_idx_.resize(col_ptr_.back());
  diag_pos_.resize(dimension_);
  for (int c = 0; c < nb; ++c) {
    for (int jj = 0; jj < block_dim_[c]; ++jj) {
      const int j = block_offset_[c] + jj;
      int p = col_ptr_[j];
      for (int u = upper_begin[c]; u < upper_begin[c + 1]; ++u) {
        const auto [r, offset] = upper[u];
        const int n = (r == c) ? jj + 1 : block_dim_[r];
        for (int ii = 0; ii < n; ++ii) row_idx_[p++] = block_offset_[r] + ii;
      }
      diag_pos_[j] = p - 1;
    }
  }
  // Pair offsets: for each column block c, its rows' start positions in a dense table, then
  // every factor key pair (a, b) with block[b] = c reads its offset there (one pass over the
  // factors touching c instead of a binary search per pair: the yaw and the clock blocks meet
  // hundreds of blocks).
  pair_offset_begin_.assign(nf + 1, 0);
  for (std::size_t i = 0; i < nf; ++i) {
    const int n = factor_block_begin_[i + 1] - factor_block_begin_[i];
    pair_offset_begin_[i + 1] = pair_offset_begin_[i] + n * n;
  }
  pair_offsets_.assign(total_pairs, -1);
  std::vector<int> start(nb, -1);
  for (int c = 0; c < nb; ++c) {
    for (int u = upper_begin[c]; u < upper_begin[c + 1]; ++u) start[upper[u].first] = upper[u].second;
    for (int t = touch_begin[c]; t < touch_begin[c + 1]; ++t) {
      const auto [i, b] = touching[t];
      const int* blocks = factor_blocks_.data() + factor_block_begin_[i];
      const int n = factor_block_begin_[i + 1] - factor_block_begin_[i];
      int* pairs = pair_offsets_.data() + pair_offset_begin_[i];
      for (int a = 0; a < n; ++a)
        if (blocks[a] <= c) pairs[a * n + b] = start[blocks[a]];
    }
    for (int u = upper_begin[c]; u < upper_begin[c + 1]; ++u) start[upper[u].first] = -1;
  }
  hessian_.assign(row_idx_.size(), 0.0);
  gradient_ = Eigen::VectorXd::Zero(dimension_);
  linearized_.resize(nf);
}

SparseLinearSystem::FactorLayout SparseLinearSystem::layout(std::size_t i) const {
  const int n = factor_block_begin_[i + 1] - factor_block_begin_[i];
  return FactorLayout{std::span<const int>(factor_blocks_.data() + factor_block_begin_[i], n),
                      std::span<const int>(pair_offsets_.data() + pair_offset_begin_[i], static_cast<std::size_t>(n) * n)};
}

void SparseLinearSystem::reuseStorageOf(SparseLinearSystem& previous) {
  const std::vector<FactorHandle>& old_handles = previous.handles_;
  if (!std::is_sorted(handles_.begin(), handles_.end()) || !std::is_sorted(old_handles.begin(), old_handles.end()))
    return;
  std::size_t j = 0;
  for (std::size_t i = 0; i < handles_.size() && j < old_handles.size(); ++i) {
    while (j < old_handles.size() && old_handles[j] < handles_[i]) ++j;
    if (j < old_handles.size() && old_handles[j] == handles_[i]) {
      // With its stamps: linearize() keeps it if the factor and its variables did not change.
      linearized_[i] = std::move(previous.linearized_[j]);
      previous.linearized_[j] = LinearizedFactor{};
      ++j;
    }
  }
}

int SparseLinearSystem::blockIndex(Key key) const {
  auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  if (it == keys_.end() || *it != key)
    throw std::out_of_range("SparseLinearSystem: " + keyToString(key) + " is not in the system");
  return static_cast<int>(it - keys_.begin());
}

bool SparseLinearSystem::sameStructure(const SparseLinearSystem& other) const {
  return keys_ == other.keys_ && block_dim_ == other.block_dim_ && neighbor_begin_ == other.neighbor_begin_ &&
         neighbors_ == other.neighbors_;
}

void SparseLinearSystem::forgetLinearizations() {
  for (LinearizedFactor& lin : linearized_) lin.factor_revision = 0;
}

void SparseLinearSystem::linearize(const Values& values) {
  std::fill(hessian_.begin(), hessian_.end(), 0.0);
  gradient_.setZero();
  cost_ = 0.0;
  invalid_.clear();
  evaluated_ = 0;
  block_revision_.resize(keys_.size());
  for (std::size_t b = 0; b < keys_.size(); ++b) block_revision_[b] = values.revision(keys_[b]);
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    const Factor& f = *graph_->at(handles_[i]);
    LinearizedFactor& lin = linearized_[i];
    const std::span<const int> blocks = factorBlocks(static_cast<int>(i));
    // Kept when it was computed from this factor's content at these variables' contents (the
    // same stamps): evaluating it again would give the same numbers.
    bool unchanged = lin.valid && lin.factor_revision == f.revision() && lin.variable_revisions.size() == blocks.size();
    for (std::size_t a = 0; unchanged && a < blocks.size(); ++a)
      unchanged = lin.variable_revisions[a] == block_revision_[blocks[a]];
    if (!unchanged) {
      ++evaluated_;
      if (!f.linearize(values, lin)) {
        invalid_.push_back(handles_[i]);
        continue;
      }
      lin.factor_revision = f.revision();
      lin.variable_revisions.resize(blocks.size());
      for (std::size_t a = 0; a < blocks.size(); ++a) lin.variable_revisions[a] = block_revision_[blocks[a]];
    }
    cost_ += lin.cost;
    accumulate(i, lin);
  }
}

void SparseLinearSystem::accumulate(std::size_t i, const LinearizedFactor& lin) {
  const FactorLayout layout = this->layout(i);
  const int n = static_cast<int>(layout.blocks.size());
  const int m = static_cast<int>(lin.b.size());
  int w = 0;
  for (int a = 0; a < n; ++a) w += block_dim_[layout.blocks[a]];
  if (static_cast<long>(m) * w * w <= 16384) {
    // Small factors (vision 2 × 13, pseudorange, clock, IMU 15 × 30): one short dot product
    // per entry of H is the cheapest (a Gram matrix of the stacked blocks measured 15 % slower
    // on the reference window, for the copy and the lower triangle it also forms).
    // Raw loops over the column-major blocks (Eigen's dynamic-size dot and GEMV cost more in
    // set-up than in arithmetic at m = 1 or 2 rows); m = 1, 2 and 15 (IMU) fixed at compile time.
    switch (m) {
      case 1: accumulateSmall<1>(layout, lin, m); break;
      case 2: accumulateSmall<2>(layout, lin, m); break;
      case 15: accumulateSmall<15>(layout, lin, m); break;  // IMU
      default: accumulateSmall<0>(layout, lin, m); break;
    }
    return;
  }
  // Large factors (the marginalization's dense prior, ~70-130 rows on as many columns): the
  // blocks side by side, Ā = [A_0 … A_{n−1}] (m × w), one blocked product G = ĀᵀĀ (or the
  // factor's own constant Gram matrix: the prior's R never changes) and ḡ = Āᵀb, scattered
  // block by block into H's upper triangle and g.
  local_offset_.resize(n);
  w = 0;
  for (int a = 0; a < n; ++a) {
    local_offset_[a] = w;
    w += block_dim_[layout.blocks[a]];
  }
  if (stacked_.size() < static_cast<std::size_t>(m) * w) stacked_.resize(static_cast<std::size_t>(m) * w);
  if (gram_.size() < static_cast<std::size_t>(w) * w + w) gram_.resize(static_cast<std::size_t>(w) * w + w);
  Eigen::Map<Eigen::MatrixXd> A(stacked_.data(), m, w);
  Eigen::Map<Eigen::MatrixXd> G(gram_.data(), w, w);
  Eigen::Map<Eigen::VectorXd> g(gram_.data() + static_cast<std::size_t>(w) * w, w);
  for (int a = 0; a < n; ++a) A.middleCols(local_offset_[a], lin.A[a].cols()) = lin.A[a];
  const Factor& factor = *graph_->at(handles_[i]);
  const Eigen::MatrixXd* constant_gram = factor.robustLoss() == nullptr ? factor.constantGram() : nullptr;
  const bool use_constant = constant_gram != nullptr && constant_gram->rows() == w && constant_gram->cols() == w;
  if (!use_constant) G.noalias() = A.transpose() * A;
  const double* gram = use_constant ? constant_gram->data() : G.data();
  g.noalias() = A.transpose() * lin.b;
  for (int a = 0; a < n; ++a) {
    const int r = layout.blocks[a];
    gradient_.segment(block_offset_[r], block_dim_[r]) += g.segment(local_offset_[a], block_dim_[r]);
    for (int b = 0; b < n; ++b) {
      const int offset = layout.pair_offsets[a * n + b];
      if (offset < 0) continue;
      const int c = layout.blocks[b];
      for (int jj = 0; jj < block_dim_[c]; ++jj) {
        double* column = hessian_.data() + col_ptr_[block_offset_[c] + jj] + offset;
        const double* gcol = gram + static_cast<std::size_t>(local_offset_[b] + jj) * w + local_offset_[a];
        const int n_rows = (r == c) ? jj + 1 : block_dim_[r];
        for (int ii = 0; ii < n_rows; ++ii) column[ii] += gcol[ii];
      }
    }
  }
}

namespace {

// H_ab += A_aᵀ A_b for one pair of a small factor's column-major blocks (M rows; dr × dc, the
// upper triangle only when diagonal): column jj of the pair starts at hessian[col_ptr[col0 + jj]
// + offset]. M, DR and DC are fixed at compile time for the window's block sizes (1, 3, 4, 6),
// 0 meaning "given at run time": with the loops unrolled, an entry is its multiply-adds and
// not the loop around them (the accumulation was 20 % of the estimator's keyframe). The sums
// are formed in the same order either way (s = 0, then + A_a(k, ii) A_b(k, jj) for k = 0, 1, …).
template <int M, int DR, int DC, bool kDiagonal>
void addPairBlock(double* hessian, const int* col_ptr, int col0, int offset, const double* Aa, const double* Ab,
                  int m_runtime, int dr_runtime, int dc_runtime) {
  const int m = M > 0 ? M : m_runtime;
  const int dr = DR > 0 ? DR : dr_runtime;
  const int dc = DC > 0 ? DC : dc_runtime;
  for (int jj = 0; jj < dc; ++jj) {
    double* column = hessian + col_ptr[col0 + jj] + offset;
    const double* bj = Ab + static_cast<std::size_t>(jj) * m;
    const int n_rows = kDiagonal ? jj + 1 : dr;
    for (int ii = 0; ii < n_rows; ++ii) {  // H_ab(ii, jj) += A_a(:, ii) · A_b(:, jj)
      const double* ai = Aa + static_cast<std::size_t>(ii) * m;
      double s = 0.0;
      for (int k = 0; k < m; ++k) s += ai[k] * bj[k];
      column[ii] += s;
    }
  }
}

using PairBlockKernel = void (*)(double*, const int*, int, int, const double*, const double*, int, int, int);

template <int M, int DR>
PairBlockKernel pairBlockKernel(int dc) {
  switch (dc) {
    case 1: return &addPairBlock<M, DR, 1, false>;
    case 3: return &addPairBlock<M, DR, 3, false>;
    case 4: return &addPairBlock<M, DR, 4, false>;
    case 6: return &addPairBlock<M, DR, 6, false>;
    default: return &addPairBlock<M, DR, 0, false>;
  }
}

template <int M>
PairBlockKernel pairBlockKernel(int dr, int dc, bool diagonal) {
  if (diagonal) {
    switch (dr) {
      case 1: return &addPairBlock<M, 1, 1, true>;
      case 3: return &addPairBlock<M, 3, 3, true>;
      case 4: return &addPairBlock<M, 4, 4, true>;
      case 6: return &addPairBlock<M, 6, 6, true>;
      default: return &addPairBlock<M, 0, 0, true>;
    }
  }
  switch (dr) {
    case 1: return pairBlockKernel<M, 1>(dc);
    case 3: return pairBlockKernel<M, 3>(dc);
    case 4: return pairBlockKernel<M, 4>(dc);
    case 6: return pairBlockKernel<M, 6>(dc);
    default: return pairBlockKernel<M, 0>(dc);
  }
}

}  // namespace

template <int M>
void SparseLinearSystem::accumulateSmall(const FactorLayout& layout, const LinearizedFactor& lin, int m_runtime) {
  const int m = M > 0 ? M : m_runtime;
  const int n = static_cast<int>(layout.blocks.size());
  const double* b = lin.b.data();
  for (int a = 0; a < n; ++a) {
    const int r = layout.blocks[a];
    const double* Aa = lin.A[a].data();
    double* g = gradient_.data() + block_offset_[r];
    for (int ii = 0; ii < block_dim_[r]; ++ii) {  // g_a += A_aᵀ b
      const double* ai = Aa + static_cast<std::size_t>(ii) * m;
      double s = 0.0;
      for (int k = 0; k < m; ++k) s += ai[k] * b[k];
      g[ii] += s;
    }
    for (int bb = 0; bb < n; ++bb) {
      const int offset = layout.pair_offsets[a * n + bb];
      if (offset < 0) continue;
      const int c = layout.blocks[bb];
      PairBlockKernel kernel = M > 0 ? pairBlockKernel<M>(block_dim_[r], block_dim_[c], r == c)
                                     : (r == c ? &addPairBlock<0, 0, 0, true> : &addPairBlock<0, 0, 0, false>);
      kernel(hessian_.data(), col_ptr_.data(), block_offset_[c], offset, Aa, lin.A[bb].data(), m, block_dim_[r],
             block_dim_[c]);
    }
  }
}

namespace {

// y += A x and x += Aᵀ y for one factor's column-major m × d block. The blocks are 1-6 columns
// of 1-2 rows for almost every factor: the row count is fixed at compile time for those (a call
// into Eigen's matrix-vector kernel per block cost more than its arithmetic, 13 % of the
// integrity stage on the reference window, and a runtime-length inner loop most of the rest).
template <int M>
inline void addBlockTimes(const double* A, int m_runtime, int d, const double* x, double* y) {
  const int m = M > 0 ? M : m_runtime;
  for (int c = 0; c < d; ++c, A += m)
    for (int r = 0; r < m; ++r) y[r] += A[r] * x[c];
}
template <int M>
inline void addBlockTransposeTimes(const double* A, int m_runtime, int d, const double* y, double* x) {
  const int m = M > 0 ? M : m_runtime;
  for (int c = 0; c < d; ++c, A += m) {
    double s = 0.0;
    for (int r = 0; r < m; ++r) s += A[r] * y[r];
    x[c] += s;
  }
}
inline void blockTimes(const double* A, int m, int d, const double* x, double* y) {
  switch (m) {
    case 1: addBlockTimes<1>(A, m, d, x, y); break;
    case 2: addBlockTimes<2>(A, m, d, x, y); break;
    default: addBlockTimes<0>(A, m, d, x, y); break;
  }
}
inline void blockTransposeTimes(const double* A, int m, int d, const double* y, double* x) {
  switch (m) {
    case 1: addBlockTransposeTimes<1>(A, m, d, y, x); break;
    case 2: addBlockTransposeTimes<2>(A, m, d, y, x); break;
    default: addBlockTransposeTimes<0>(A, m, d, y, x); break;
  }
}

}  // namespace

Eigen::VectorXd SparseLinearSystem::applyJacobian(const Eigen::VectorXd& x) const {
  if (x.size() != dimension_) throw std::invalid_argument("SparseLinearSystem::applyJacobian: x has the wrong size");
  Eigen::VectorXd y = Eigen::VectorXd::Zero(rows_);
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    const LinearizedFactor& lin = linearized_[i];
    if (!lin.valid) continue;
    const int m = static_cast<int>(lin.b.size());
    double* yi = y.data() + factor_row_offset_[i];
    const FactorLayout fl = layout(i);
    for (std::size_t a = 0; a < fl.blocks.size(); ++a) {
      const int blk = fl.blocks[a];
      blockTimes(lin.A[a].data(), m, block_dim_[blk], x.data() + block_offset_[blk], yi);
    }
  }
  return y;
}

void SparseLinearSystem::addFactorJacobianTimesInterleaved(int factor, const double* X, int k, double* Y) const {
  const LinearizedFactor& lin = linearized_[static_cast<std::size_t>(factor)];
  if (!lin.valid) return;
  const int m = static_cast<int>(lin.b.size());
  const FactorLayout fl = layout(static_cast<std::size_t>(factor));
  detail::addFactorTimesInterleaved(lin.A.data(), fl.blocks.data(), static_cast<int>(fl.blocks.size()), m,
                                    block_offset_.data(), block_dim_.data(), X, Y, k);
}

Eigen::MatrixXd SparseLinearSystem::applyJacobianToColumns(const Eigen::MatrixXd& X) const {
  if (X.rows() != dimension_)
    throw std::invalid_argument("SparseLinearSystem::applyJacobianToColumns: X must have dimension() rows");
  const int k = static_cast<int>(X.cols());
  const Eigen::MatrixXd Xt = X.transpose();  // k × n: column i holds unknown i of every column
  Eigen::MatrixXd Yt = Eigen::MatrixXd::Zero(k, rows_);
  for (std::size_t i = 0; i < handles_.size(); ++i)
    addFactorJacobianTimesInterleaved(static_cast<int>(i), Xt.data(),
                                      k, Yt.data() + static_cast<std::size_t>(factor_row_offset_[i]) * k);
  return Yt.transpose();
}

Eigen::VectorXd SparseLinearSystem::applyJacobianTranspose(const Eigen::VectorXd& y) const {
  if (y.size() != rows_) throw std::invalid_argument("SparseLinearSystem::applyJacobianTranspose: y has the wrong size");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(dimension_);
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    const LinearizedFactor& lin = linearized_[i];
    if (!lin.valid) continue;
    const int m = static_cast<int>(lin.b.size());
    const double* yi = y.data() + factor_row_offset_[i];
    const FactorLayout fl = layout(i);
    for (std::size_t a = 0; a < fl.blocks.size(); ++a) {
      const int blk = fl.blocks[a];
      blockTransposeTimes(lin.A[a].data(), m, block_dim_[blk], yi, x.data() + block_offset_[blk]);
    }
  }
  return x;
}

Eigen::VectorXd SparseLinearSystem::whitenedErrors() const {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows_);
  for (std::size_t i = 0; i < handles_.size(); ++i)
    if (linearized_[i].valid) b.segment(factor_row_offset_[i], linearized_[i].b.size()) = linearized_[i].b;
  return b;
}

Eigen::MatrixXd SparseLinearSystem::denseJacobian() const {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows_, dimension_);
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    const LinearizedFactor& lin = linearized_[i];
    if (!lin.valid) continue;
    const FactorLayout fl = layout(i);
    for (std::size_t a = 0; a < fl.blocks.size(); ++a) {
      const int blk = fl.blocks[a];
      A.block(factor_row_offset_[i], block_offset_[blk], lin.b.size(), block_dim_[blk]) = lin.A[a];
    }
  }
  return A;
}

Eigen::MatrixXd SparseLinearSystem::denseHessian() const {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dimension_, dimension_);
  for (int j = 0; j < dimension_; ++j)
    for (int p = col_ptr_[j]; p < col_ptr_[j + 1]; ++p) {
      H(row_idx_[p], j) = hessian_[p];
      H(j, row_idx_[p]) = hessian_[p];
    }
  return H;
}

}  // namespace imgiv
