// What is read from a SelectedInverse (selected_inverse.h) for the integrity layer: the row
// forms a_rᵀ Σ_ff a_r of a factor's rows (leverages), planned once per analysis for every
// factor of a system, the factor's block A_F Σ_FF A_Fᵀ of the hat matrix, and Σ x on a few
// variable blocks.
#include "imgiv/core/selected_inverse.h"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Core>

#include "dense_product_kernels.h"

namespace imgiv {

namespace {

// The terms of block a (its columns t) of rowForms below, added to q_out.
template <int M>
void rowFormsOfBlock(const double* sel, const int* Lp, const int* position, const int* dims, const int* start,
                     const double* const* A, int count, int m, int a, double* q_out, double* work) {
  using Vec = Eigen::Matrix<double, (M > 0 ? M : Eigen::Dynamic), 1>;
  using Column = Eigen::Map<const Vec>;  // column u of a block: its m rows
  Eigen::Map<Vec> v(work, m), q(q_out, m);
  const int da = dims[a];
  const double* Aa = A[a];
  for (int t = 0; t < da; ++t) {
    const double* col = sel + Lp[position[a] + t] - t;  // col[u] = Σ(a_u, a_t), u ≥ t
    const Column at(Aa + static_cast<std::size_t>(t) * m, m);
    v.noalias() = (0.5 * col[t]) * at;
    for (int u = t + 1; u < da; ++u) v.noalias() += col[u] * Column(Aa + static_cast<std::size_t>(u) * m, m);
    for (int b = a + 1; b < count; ++b) {
      const double* cb = col + start[b * count + a];  // cb[u] = Σ(b_u, a_t)
      const double* Ab = A[b];
      auto add = [&](int u) { v.noalias() += cb[u] * Column(Ab + static_cast<std::size_t>(u) * m, m); };
      switch (dims[b]) {  // the block sizes of vision and GNSS factors, unrolled (same order)
        case 1: add(0); break;
        case 3: add(0), add(1), add(2); break;
        default:
          for (int u = 0; u < dims[b]; ++u) add(u);
      }
    }
    q.noalias() += 2.0 * at.cwiseProduct(v);
  }
}

// q_r = a_rᵀ Σ_ff a_r over the m rows of [A_1 … A_k] (A_a m × d_a, column-major), Σ_ff
// read in place, with the blocks in elimination order (position[0] < position[1] < …): then
// Σ(b_u, a_t) for b after a lies in column t of a, start[b] − t entries below its first row, and
//   q_r = Σ_c a_rc (Σ_cc a_rc + 2 Σ_{k after c} Σ_kc a_rk)
// runs column c of Σ_ff by column, each read once and contiguously, for the m rows at once
// (M > 0 fixes m at compile time and keeps the running sums local: q_out is written once at
// the end, not zeroed and read back, which stalled on store forwarding).
template <int M>
void rowForms(const double* sel, const int* Lp, const int* position, const int* dims, const int* start,
              const double* const* A, int count, int m, double* q_out, double* work) {
  double fixed[M > 0 ? M : 1], sums[M > 0 ? M : 1] = {};
  double* q = M > 0 ? sums : q_out;
  if constexpr (M == 0) std::fill(q_out, q_out + m, 0.0);
  for (int a = 0; a < count; ++a) rowFormsOfBlock<M>(sel, Lp, position, dims, start, A, count, m, a, q, M > 0 ? fixed : work);
  if constexpr (M > 0) std::copy(sums, sums + M, q_out);
}

}  // namespace

void SelectedInverse::sortFormBlocks(const int* blocks, int count, int* order, int* position, int* dims,
                                          int* start) const {
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  // Insertion sort: a factor has a few blocks.
  for (int a = 0; a < count; ++a) {
    const int p = inverse_perm[block_offset_[blocks[a]]];
    int i = a;
    for (; i > 0 && position[i - 1] > p; --i) {
      position[i] = position[i - 1];
      order[i] = order[i - 1];
    }
    position[i] = p;
    order[i] = a;
  }
  for (int a = 0; a < count; ++a) dims[a] = block_dim_[blocks[order[a]]];
  // start[b·count + a], b after a: where b's rows begin in the first column of a.
  for (int a = 0; a < count; ++a)
    for (int b = a + 1; b < count; ++b) {
      const int s = blockPairStart(blocks[order[a]], blocks[order[b]]);
      if (s < 0) throw std::out_of_range("SelectedInverse: block pair outside the pattern of L");
      start[b * count + a] = s;
    }
}

namespace {

// rowForms for factors of M = 1 or 2 rows (pseudoranges, vision: most of the rows) with the
// block dimensions fixed at compile time (1, 3 and 4; others through rowForms): for block a, the
// sums v_t of its DA columns are kept together while the later blocks are added, DA × DB
// products per block pair with no loop of unknown length. Each v_t receives the same terms in
// the same order as in rowForms, and q the same a_t ∘ v_t in the same order: the same bits.
template <int M>
using RowVec = Eigen::Matrix<double, M, 1>;

// DB = 0: the later block's dimension db given at run time.
template <int M, int DA, int DB>
inline void addLaterBlock(RowVec<M> (&v)[DA], const double* const (&col)[DA], int start, const double* Ab,
                          int db = DB) {
  const int nb = DB > 0 ? DB : db;
  for (int t = 0; t < DA; ++t) {
    const double* cb = col[t] + start;  // cb[u] = Σ(b_u, a_t)
    for (int u = 0; u < nb; ++u) v[t].noalias() += cb[u] * Eigen::Map<const RowVec<M>>(Ab + u * M);
  }
}

template <int M, int DA>
inline void blockRowForms(const double* sel, const int* Lp, const int* position, const int* dims, const int* start,
                          const double* const* A, int count, int a, RowVec<M>& q) {
  using Column = Eigen::Map<const RowVec<M>>;
  const double* Aa = A[a];
  const double* col[DA];
  RowVec<M> v[DA];
  for (int t = 0; t < DA; ++t) {
    col[t] = sel + Lp[position[a] + t] - t;  // col[t][u] = Σ(a_u, a_t), u ≥ t
    v[t].noalias() = (0.5 * col[t][t]) * Column(Aa + t * M);
    for (int u = t + 1; u < DA; ++u) v[t].noalias() += col[t][u] * Column(Aa + u * M);
  }
  for (int b = a + 1; b < count; ++b) {
    const int sb = start[b * count + a];
    switch (dims[b]) {
      case 1: addLaterBlock<M, DA, 1>(v, col, sb, A[b]); break;
      case 3: addLaterBlock<M, DA, 3>(v, col, sb, A[b]); break;
      case 4: addLaterBlock<M, DA, 4>(v, col, sb, A[b]); break;
      default: addLaterBlock<M, DA, 0>(v, col, sb, A[b], dims[b]);
    }
  }
  for (int t = 0; t < DA; ++t) q.noalias() += 2.0 * Column(Aa + t * M).cwiseProduct(v[t]);
}

template <int M>
void fewRowForms(const double* sel, const int* Lp, const int* position, const int* dims, const int* start,
                 const double* const* A, int count, double* q_out) {
  RowVec<M> q = RowVec<M>::Zero();
  for (int a = 0; a < count; ++a) {
    switch (dims[a]) {
      case 1: blockRowForms<M, 1>(sel, Lp, position, dims, start, A, count, a, q); break;
      case 3: blockRowForms<M, 3>(sel, Lp, position, dims, start, A, count, a, q); break;
      case 4: blockRowForms<M, 4>(sel, Lp, position, dims, start, A, count, a, q); break;
      default: {  // the generic loop for this block (rowForms' body for one a)
        double one[M];
        rowFormsOfBlock<M>(sel, Lp, position, dims, start, A, count, M, a, q.data(), one);
      }
    }
  }
  for (int r = 0; r < M; ++r) q_out[r] = q[r];
}

// q = (a_rᵀ Σ_ff a_r)_r for the m rows, the blocks sorted (see rowForms).
void sortedRowForms(const double* sel, const int* Lp, const int* position, const int* dims, const int* start,
                    const double* const* sorted_A, int count, int m, double* q, CacheAlignedVector<double>& work) {
  switch (m) {
    case 1: fewRowForms<1>(sel, Lp, position, dims, start, sorted_A, count, q); break;
    case 2: fewRowForms<2>(sel, Lp, position, dims, start, sorted_A, count, q); break;
    case 15: rowForms<15>(sel, Lp, position, dims, start, sorted_A, count, m, q, nullptr); break;  // IMU
    default:
      work.resize(static_cast<std::size_t>(m));
      rowForms<0>(sel, Lp, position, dims, start, sorted_A, count, m, q, work.data());
      break;
  }
}

}  // namespace

void SelectedInverse::rowForms(const int* blocks, int count, const double* const* A, int m,
                                                   double* out) const {
  requireReady();
  ensureBlockStructure();
  // Scratch buffers that grow to the largest factor (a marginalization prior can have dozens
  // of blocks).
  const std::size_t nc = static_cast<std::size_t>(count);
  if (form_order_.size() < nc) form_order_.resize(nc), form_position_.resize(nc), form_dims_.resize(nc), form_A_.resize(nc);
  if (form_start_.size() < nc * nc) form_start_.resize(nc * nc);
  int* order = form_order_.data();
  int* position = form_position_.data();
  sortFormBlocks(blocks, count, order, position, form_dims_.data(), form_start_.data());
  if (count > 0 && position[0] < from_)
    throw std::out_of_range("SelectedInverse: block outside the computed part of the inverse");
  for (int a = 0; a < count; ++a) form_A_[static_cast<std::size_t>(a)] = A[order[a]];
  sortedRowForms(selected_.data(), factorization_.factorColumns().p, position, form_dims_.data(),
                 form_start_.data(), form_A_.data(), count, m, out, form_work_);
}

void SelectedInverse::factorRowForms(const SparseLinearSystem& system, double* h) const {
  requireReady();
  ensureBlockStructure();
  if (system.dimension() != factorization_.dimension() || system.numBlocks() != static_cast<int>(block_dim_.size()))
    throw std::invalid_argument("SelectedInverse::factorRowForms: not the analyzed system");
  RowFormPlan& plan = form_plan_;
  if (plan.system != &system || plan.analysis != factorization_.analysisCount() ||
      plan.factor_block_begin != system.factorBlockBegin() || plan.factor_blocks != system.concatenatedFactorBlocks()) {
    plan = {};
    plan.factor_blocks = system.concatenatedFactorBlocks();
    plan.factor_block_begin = system.factorBlockBegin();
    const std::vector<int>& begin = plan.factor_block_begin;
    const int nf = static_cast<int>(begin.size()) - 1;
    plan.start_begin.assign(1, 0);
    for (int i = 0; i < nf; ++i) {
      const int count = begin[i + 1] - begin[i];
      plan.start_begin.push_back(plan.start_begin.back() + count * count);
    }
    plan.order.resize(plan.factor_blocks.size());
    plan.position.resize(plan.order.size());
    plan.dims.resize(plan.order.size());
    plan.start.assign(static_cast<std::size_t>(plan.start_begin.back()), -1);
    for (int i = 0; i < nf; ++i) {
      const int b0 = begin[i];
      sortFormBlocks(plan.factor_blocks.data() + b0, begin[i + 1] - b0, plan.order.data() + b0,
                     plan.position.data() + b0, plan.dims.data() + b0, plan.start.data() + plan.start_begin[i]);
    }
    plan.system = &system;
    plan.analysis = factorization_.analysisCount();
  }
  const int* Lp = factorization_.factorColumns().p;
  const std::vector<int>& begin = plan.factor_block_begin;
  const int nf = static_cast<int>(begin.size()) - 1;
  for (int i = 0; i < nf; ++i) {
    const LinearizedFactor& lin = system.linearizedFactor(i);
    if (!lin.valid) continue;
    const int b0 = begin[i], count = begin[i + 1] - b0;
    if (count > 0 && plan.position[b0] < from_)
      throw std::out_of_range("SelectedInverse: block outside the computed part of the inverse");
    if (form_A_.size() < static_cast<std::size_t>(count)) form_A_.resize(static_cast<std::size_t>(count));
    for (int a = 0; a < count; ++a) form_A_[static_cast<std::size_t>(a)] = lin.A[plan.order[b0 + a]].data();
    sortedRowForms(selected_.data(), Lp, plan.position.data() + b0, plan.dims.data() + b0,
                   plan.start.data() + plan.start_begin[i], form_A_.data(), count, static_cast<int>(lin.b.size()),
                   h + system.factorRowOffset(i), form_work_);
  }
}

void SelectedInverse::factorGram(const int* blocks, int count, const double* const* A, int m,
                                                     double* out) const {
  int d = 0;
  for (int a = 0; a < count; ++a) d += block_dim_[blocks[a]];
  const std::size_t ds = static_cast<std::size_t>(d), ms = static_cast<std::size_t>(m);
  gram_sigma_.resize(ds * ds);
  jointBlock(blocks, count, gram_sigma_.data());
  for (std::size_t c = 0; c < ds; ++c)  // the upper triangle from the lower
    for (std::size_t r = c + 1; r < ds; ++r) gram_sigma_[r * ds + c] = gram_sigma_[c * ds + r];
  // A_F (m × d) and A_Fᵀ (d × m), then T = Σ_FF A_Fᵀ and out = A_F T.
  gram_a_.resize(ms * ds);
  gram_at_.resize(ds * ms);
  for (int a = 0, off = 0; a < count; off += block_dim_[blocks[a]], ++a)
    for (int c = 0; c < block_dim_[blocks[a]]; ++c)
      for (int r = 0; r < m; ++r) {
        const double v = A[a][static_cast<std::size_t>(c) * ms + static_cast<std::size_t>(r)];
        gram_a_[static_cast<std::size_t>(off + c) * ms + static_cast<std::size_t>(r)] = v;
        gram_at_[static_cast<std::size_t>(r) * ds + static_cast<std::size_t>(off + c)] = v;
      }
  gram_t_.resize(ds * ms);
  detail::denseProduct(gram_sigma_.data(), d, gram_at_.data(), d, gram_t_.data(), d, d, d, m);
  detail::denseProduct(gram_a_.data(), m, gram_t_.data(), d, out, m, m, d, m);
}

bool SelectedInverse::hasBlockPair(int a, int b) const {
  if (!ready()) return false;
  ensureBlockStructure();
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  const int pa = inverse_perm[block_offset_[a]], pb = inverse_perm[block_offset_[b]];
  if (std::min(pa, pb) < from_) return false;
  return a == b || (pa < pb ? blockPairStart(a, b) : blockPairStart(b, a)) >= 0;
}

void SelectedInverse::multiply(std::span<const int> from, std::span<const int> to, const double* x,
                                                   double* y) const {
  requireReady();
  ensureBlockStructure();
  const std::vector<int>& inverse_perm = factorization_.inversePermutation();
  const int* Lp = factorization_.factorColumns().p;
  const double* sel = selected_.data();
  for (int a : from) {
    const int da = block_dim_[a], pa = inverse_perm[block_offset_[a]];
    const double* xa = x + block_offset_[a];
    for (int b : to) {
      const int db = block_dim_[b], pb = inverse_perm[block_offset_[b]];
      if (std::min(pa, pb) < from_)
        throw std::out_of_range("SelectedInverse: block outside the computed part of the inverse");
      double* yb = y + block_offset_[b];
      if (a == b) {
        for (int t = 0; t < da; ++t) {  // column t of the block: Σ(a_u, a_t) for u ≥ t
          const double* col = sel + Lp[pa + t] - t;
          double acc = col[t] * xa[t];
          for (int u = t + 1; u < da; ++u) {
            yb[u] += col[u] * xa[t];
            acc += col[u] * xa[u];
          }
          yb[t] += acc;
        }
        continue;
      }
      const bool a_first = pa < pb;
      const int start = a_first ? blockPairStart(a, b) : blockPairStart(b, a);
      if (start < 0) throw std::out_of_range("SelectedInverse: block pair outside the pattern of L");
      if (a_first) {
        for (int t = 0; t < da; ++t) {
          const double* col = sel + Lp[pa + t] + (start - t);  // col[u] = Σ(b_u, a_t)
          for (int u = 0; u < db; ++u) yb[u] += col[u] * xa[t];
        }
      } else {
        for (int u = 0; u < db; ++u) {
          const double* col = sel + Lp[pb + u] + (start - u);  // col[t] = Σ(a_t, b_u)
          double acc = 0.0;
          for (int t = 0; t < da; ++t) acc += col[t] * xa[t];
          yb[u] += acc;
        }
      }
    }
  }
}

}  // namespace imgiv
