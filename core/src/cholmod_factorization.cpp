#include "imgiv/core/cholmod_factorization.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <Eigen/Dense>

#include <camd.h>
#include <cholmod.h>

#include "dense_product_kernels.h"
#include "interleaved_kernels.h"

namespace imgiv {

struct CholmodFactorization::Cholmod {
  cholmod_common common;
  cholmod_factor* L = nullptr;
  Cholmod() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SIMPLICIAL;  // explicit columns for the Takahashi recursion
    common.final_ll = 0;                     // keep L D Lᵀ
    common.nmethods = 1;
    // Our block-level CAMD ordering is applied before CHOLMOD sees the matrix (P H Pᵀ, see
    // analyze()): CHOLMOD factors it in its natural order, which spares the two permuted
    // transposes (and their allocations) its simplicial path makes at every factorization.
    common.method[0].ordering = CHOLMOD_NATURAL;
    common.postorder = 0;                       // keep the constrained order as given
    common.print = 0;
    common.error_handler = nullptr;
  }
  ~Cholmod() {
    if (L) cholmod_free_factor(&L, &common);
    cholmod_finish(&common);
  }
};

namespace {

// A cholmod_sparse view of an upper triangle in compressed columns (no copy).
cholmod_sparse wrapUpper(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx, const double* values) {
  cholmod_sparse A;
  std::memset(&A, 0, sizeof(A));
  A.nrow = A.ncol = static_cast<size_t>(n);
  A.nzmax = row_idx.size();
  A.p = const_cast<int*>(col_ptr.data());
  A.i = const_cast<int*>(row_idx.data());
  A.x = const_cast<double*>(values);
  A.stype = 1;
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  return A;
}

// U = L_JJ⁻¹ for the unit lower n × n block of L on columns [j0, j0 + n) whose column c holds
// L_JJ(c.., c) from its diagonal on (Lx[Lp[j0 + c] + (u − c)] = L_JJ(u, c)): row by row,
// U_i = e_i − Σ_{l<i} L_il U_l (row l is zero right of its diagonal), into U row-major and
// Ut = U column-major (n × n each). Lrow: n × n scratch for L_JJ's strict lower part row-major,
// so that row i's L_il are contiguous.
void unitLowerInverse(const int* Lp, const double* Lx, int j0, int n, double* U, double* Ut, double* Lrow) {
  const std::size_t ns = static_cast<std::size_t>(n);
  for (int c = 0; c < n; ++c) {
    const double* col = Lx + Lp[j0 + c];
    for (int i = c + 1; i < n; ++i) Lrow[static_cast<std::size_t>(i) * ns + static_cast<std::size_t>(c)] = col[i - c];
  }
  std::fill(U, U + ns * ns, 0.0);
  for (int i = 0; i < n; ++i) {
    double* __restrict ui = U + static_cast<std::size_t>(i) * ns;
    const double* li = Lrow + static_cast<std::size_t>(i) * ns;
    ui[i] = 1.0;
    for (int l = 0; l < i; ++l) {
      const double lil = li[l];
      const double* __restrict ul = U + static_cast<std::size_t>(l) * ns;
      for (int c = 0; c <= l; ++c) ui[c] -= lil * ul[c];
    }
  }
  for (std::size_t i = 0; i < ns; ++i)
    for (std::size_t c = 0; c < ns; ++c) Ut[c * ns + i] = U[i * ns + c];
}

}  // namespace

CholmodFactorization::CholmodFactorization(double pivot_tolerance)
    : cholmod_(std::make_unique<Cholmod>()), pivot_tolerance_(pivot_tolerance) {}

CholmodFactorization::~CholmodFactorization() = default;

void CholmodFactorization::release() {
  if (cholmod_->L) cholmod_free_factor(&cholmod_->L, &cholmod_->common);
  factorized_ = false;
  selected_inverse_ready_ = false;
}

namespace {
// The rank of each block's constraint group among the system's groups (0 for the smallest):
// CAMD's constraint array, which the analysis depends on, not the group numbers themselves.
std::vector<int> groupRanks(const SparseLinearSystem& system, const OrderingConstraints& constraints) {
  const int nb = system.numBlocks();
  std::vector<int> groups(nb);
  for (int b = 0; b < nb; ++b) groups[b] = constraints.groupOf(system.keys()[b]);
  std::map<int, int> group_rank;
  for (int g : groups) group_rank.emplace(g, 0);
  int rank = 0;
  for (auto& entry : group_rank) entry.second = rank++;
  for (int& g : groups) g = group_rank[g];
  return groups;
}
}  // namespace

bool CholmodFactorization::prepare(const SparseLinearSystem& system,
                                   const OrderingConstraints& constraints) {
  // The analysis is a function of the block shape only (the blocks' dimensions, their
  // neighbours in column order, their constraint ranks), not of the keys: a sliding window
  // whose shape repeats with new keys reuses it, and gets the same ordering and pattern of L
  // that a new analysis would compute.
  if (cholmod_->L && static_cast<int>(analyzed_dims_.size()) == system.numBlocks() &&
      analyzed_neighbor_pointers_ == system.neighborPointers() && analyzed_neighbors_ == system.neighborIndices()) {
    bool same_dims = true;
    for (int b = 0; b < system.numBlocks() && same_dims; ++b) same_dims = system.blockDim(b) == analyzed_dims_[b];
    if (same_dims && groupRanks(system, constraints) == analyzed_group_ranks_) return false;
  }
  analyze(system, constraints);
  return true;
}

void CholmodFactorization::analyze(const SparseLinearSystem& system,
                                   const OrderingConstraints& constraints) {
  release();
  n_ = system.dimension();
  const int nb = system.numBlocks();

  // Block-level ordering: CAMD on the block adjacency graph with the constraint groups.
  std::vector<int> C = groupRanks(system, constraints), P(nb);
  const bool constrained = std::any_of(C.begin(), C.end(), [](int rank) { return rank > 0; });
  // The system's compressed block adjacency is CAMD's input as it is.
  const std::vector<int>& Ap = system.neighborPointers();
  const std::vector<int>& Ai = system.neighborIndices();
  const int no_edges = 0;  // CAMD wants a valid pointer even for a graph without edges
  if (nb > 0) {
    double control[CAMD_CONTROL], info[CAMD_INFO];
    camd_defaults(control);
    const int status = camd_order(nb, Ap.data(), Ai.empty() ? &no_edges : Ai.data(), P.data(),
                                  control, info, constrained ? C.data() : nullptr);
    if (status != CAMD_OK && status != CAMD_OK_BUT_JUMBLED)
      throw std::runtime_error("CholmodFactorization: CAMD ordering failed, status " +
                               std::to_string(status));
  }
  perm_.clear();
  perm_.reserve(n_);
  for (int k = 0; k < nb; ++k)
    for (int d = 0; d < system.blockDim(P[k]); ++d) perm_.push_back(system.blockOffset(P[k]) + d);
  inverse_perm_.assign(n_, 0);
  for (int k = 0; k < n_; ++k) inverse_perm_[perm_[k]] = k;

  // The upper triangle of P H Pᵀ: entry (i, j) of H's upper triangle goes to (min, max) of
  // their elimination positions; rows sorted within each column by two counting passes (by
  // row, then stably by column). permuted_pos_ maps the system's entries to it.
  {
    const std::vector<int>& cp = system.columnPointers();
    const std::vector<int>& ri = system.rowIndices();
    const std::size_t nnz = ri.size();
    std::vector<int> prow(nnz), pcol(nnz);
    for (int j = 0; j < n_; ++j)
      for (int p = cp[j]; p < cp[j + 1]; ++p) {
        const int a = inverse_perm_[ri[p]], b = inverse_perm_[j];
        prow[p] = std::min(a, b);
        pcol[p] = std::max(a, b);
      }
    std::vector<int> count(static_cast<std::size_t>(n_) + 1, 0), by_row(nnz);
    for (std::size_t p = 0; p < nnz; ++p) ++count[prow[p] + 1];
    for (int r = 0; r < n_; ++r) count[r + 1] += count[r];
    for (std::size_t p = 0; p < nnz; ++p) by_row[count[prow[p]]++] = static_cast<int>(p);
    permuted_col_ptr_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (std::size_t p = 0; p < nnz; ++p) ++permuted_col_ptr_[pcol[p] + 1];
    for (int c = 0; c < n_; ++c) permuted_col_ptr_[c + 1] += permuted_col_ptr_[c];
    std::vector<int> next(permuted_col_ptr_.begin(), permuted_col_ptr_.end() - 1);
    permuted_row_idx_.resize(nnz);
    permuted_pos_.resize(nnz);
    for (int p : by_row) {
      const int q = next[pcol[p]]++;
      permuted_row_idx_[q] = prow[p];
      permuted_pos_[p] = q;
    }
    permuted_values_.assign(nnz, 0.0);
    for (std::size_t p = 0; p < nnz; ++p) permuted_values_[permuted_pos_[p]] = system.hessianValues()[p];
  }
  cholmod_sparse A = wrapUpper(n_, permuted_col_ptr_, permuted_row_idx_, permuted_values_.data());
  cholmod_->L = cholmod_analyze_p(&A, nullptr, nullptr, 0, &cholmod_->common);
  if (cholmod_->L == nullptr)
    throw std::runtime_error("CholmodFactorization: cholmod_analyze_p failed, status " +
                             std::to_string(cholmod_->common.status));
  ++analysis_count_;
  analyzed_neighbor_pointers_ = system.neighborPointers();
  analyzed_neighbors_ = system.neighborIndices();
  analyzed_group_ranks_ = std::move(C);
  analyzed_dims_.resize(nb);
  for (int b = 0; b < nb; ++b) analyzed_dims_[b] = system.blockDim(b);
  work_.assign(n_, 0.0);
  block_offset_.resize(nb);
  block_dim_.resize(nb);
  column_block_.assign(n_, 0);
  for (int b = 0; b < nb; ++b) {
    block_offset_[b] = system.blockOffset(b);
    block_dim_[b] = system.blockDim(b);
    for (int d = 0; d < block_dim_[b]; ++d) column_block_[block_offset_[b] + d] = b;
  }
  block_rows_ready_ = false;
}

void CholmodFactorization::factorize(const SparseLinearSystem& system,
                                     const std::vector<double>& values) {
  if (!cholmod_->L || system.dimension() != n_)
    throw std::logic_error("CholmodFactorization::factorize: analyze the system first");
  const std::vector<double>& x = values.empty() ? system.hessianValues() : values;
  if (x.size() != system.hessianValues().size())
    throw std::invalid_argument("CholmodFactorization::factorize: values do not match the layout");
  // The same values of the same analyzed system again (an LM step from the rank check's
  // factorization, Marginals after a solve that ended undamped): the factor, and any selected
  // inverse of it, are already there.
  if (factorized_ && factorized_system_ == &system && factorized_analysis_ == analysis_count_ &&
      factorized_values_ == x)
    return;
  // block_rows_ (the block structure of L's columns) stays: it depends on the analysis only.
  factorized_ = false;
  selected_inverse_ready_ = false;
  factorized_system_ = nullptr;
  for (std::size_t p = 0; p < x.size(); ++p) permuted_values_[permuted_pos_[p]] = x[p];
  cholmod_sparse A = wrapUpper(n_, permuted_col_ptr_, permuted_row_idx_, permuted_values_.data());
  cholmod_factorize(&A, cholmod_->L, &cholmod_->common);
  cholmod_factor* L = cholmod_->L;
  if (L->is_super || L->is_ll || L->xtype != CHOLMOD_REAL)
    throw std::logic_error("CholmodFactorization: expected a simplicial LDLᵀ factor");

  // Vanishing pivots: CHOLMOD's own report (minor < n) and d_k ≤ tol · H_kk.
  const int* Lp = static_cast<const int*>(L->p);
  const double* Lx = static_cast<const double*>(L->x);
  std::vector<int> deficient;
  for (int k = 0; k < n_; ++k) {
    const double d = Lx[Lp[k]];
    const double h = x[system.diagonalPositions()[perm_[k]]];
    if (!(std::isfinite(d) && d > pivot_tolerance_ * std::max(std::abs(h), 1e-300)) ||
        static_cast<size_t>(k) >= L->minor)
      deficient.push_back(perm_[k]);
  }
  if (!deficient.empty()) {
    std::vector<Key> keys;
    std::ostringstream os;
    os << "the system is rank deficient (an unconstrained gauge or unobserved variable): "
       << "no information on";
    for (int col : deficient) {
      const int b = system.blockOfColumn(col);
      const Key key = system.keys()[b];
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
      keys.push_back(key);
      if (keys.size() <= 12) os << " " << keyToString(key);
    }
    if (keys.size() > 12) os << " ... (" << keys.size() << " variables)";
    os << "; add a prior or remove the variables";
    throw RankDeficiencyError(os.str(), keys);
  }
  factorized_ = true;
  factorized_system_ = &system;
  factorized_analysis_ = analysis_count_;
  factorized_values_.assign(x.begin(), x.end());
}

void CholmodFactorization::solveInPlace(Eigen::Ref<Eigen::VectorXd> b) const {
  if (!factorized_) throw std::logic_error("CholmodFactorization::solve: not factorized");
  if (b.size() != n_) throw std::invalid_argument("CholmodFactorization::solve: wrong size");
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  const double* Lx = static_cast<const double*>(L->x);
  double* y = work_.data();
  for (int k = 0; k < n_; ++k) y[k] = b[perm_[k]];
  for (int j = 0; j < n_; ++j) {  // L y = P b
    const double yj = y[j];
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) y[Li[p]] -= Lx[p] * yj;
  }
  for (int j = 0; j < n_; ++j) y[j] /= Lx[Lp[j]];  // D
  for (int j = n_ - 1; j >= 0; --j) {                // Lᵀ
    double yj = y[j];
    for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) yj -= Lx[p] * y[Li[p]];
    y[j] = yj;
  }
  for (int k = 0; k < n_; ++k) b[perm_[k]] = y[k];
}

Eigen::VectorXd CholmodFactorization::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = b;
  solveInPlace(x);
  return x;
}

Eigen::MatrixXd CholmodFactorization::solve(const Eigen::MatrixXd& B) const {
  if (B.cols() <= 1) {
    Eigen::MatrixXd X = B;
    for (int c = 0; c < X.cols(); ++c) solveInPlace(X.col(c));
    return X;
  }
  if (B.rows() != n_) throw std::invalid_argument("CholmodFactorization::solve: wrong size");
  Eigen::MatrixXd Xt = B.transpose();  // interleaved: column i holds unknown i of every column of B
  solveInterleavedInPlace(Xt.data(), static_cast<int>(Xt.rows()));
  return Xt.transpose();
}

void CholmodFactorization::solveInterleavedInPlace(double* X, int k, int first_position) const {
  if (!factorized_) throw std::logic_error("CholmodFactorization::solve: not factorized");
  if (k <= 0) return;
  first_position = std::clamp(first_position, 0, n_);
  if (k == 1 && first_position == 0) {
    Eigen::Map<Eigen::VectorXd> x(X, n_);
    solveInPlace(x);
    return;
  }
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  const double* Lx = static_cast<const double*>(L->x);
  const std::size_t ks = static_cast<std::size_t>(k);
  panel_.resize(static_cast<std::size_t>(n_) * ks);
  double* Y = panel_.data();
  for (int i = 0; i < n_; ++i)
    std::memcpy(Y + static_cast<std::size_t>(i) * ks, X + static_cast<std::size_t>(perm_[i]) * ks, ks * sizeof(double));
  // The three passes of solveInPlace() on each of the k columns, with exactly its arithmetic.
  detail::interleavedLdlSolve(Lp, Li, Lnz, Lx, n_, Y, k, first_position);
  for (int i = first_position; i < n_; ++i)
    std::memcpy(X + static_cast<std::size_t>(perm_[i]) * ks, Y + static_cast<std::size_t>(i) * ks, ks * sizeof(double));
}

void CholmodFactorization::computeSelectedInverse(int first_position) {
  if (!factorized_) throw std::logic_error("CholmodFactorization: not factorized");
  const cholmod_factor* L = cholmod_->L;
  const int* Lnz = static_cast<const int*>(L->nz);
  // Every entry of the columns from first_position on is written below; the others are never
  // read (selectedInverse() refuses them).
  selected_.resize(L->nzmax);
  first_position = std::clamp(first_position, 0, n_);
  if (!block_rows_ready_) buildBlockRows();

  // The trailing columns whose part of L is dense form a dense Schur complement
  // S_T = L_TT D_T L_TTᵀ, and Σ_TT = S_T⁻¹ = Uᵀ D_T⁻¹ U with U = L_TT⁻¹ (unit lower): a
  // triangular inversion, then the product in panels of columns through denseProduct (the
  // selected inverse's runs use the same kernel). Written here rather than with Eigen's
  // triangular solve and rank update, which on a block of ~50 spent more on packing than on
  // arithmetic (17 µs for the reference window's 47 columns; now 6), or LAPACK's dpotri, whose rounding
  // (and, with ATLAS, ~1 MB of scratch allocated per call) would depend on the BLAS the
  // system's alternatives select.
  int t = n_;
  while (t > 0 && Lnz[t - 1] == n_ - t + 1) --t;
  const int nT = n_ - t;
  int j = n_ - 1;
  selected_stats_ = {};
  if (nT >= 16 && first_position <= t) {
    denseTrailingInverse(t, nT);
    j = t - 1;
    selected_stats_.dense_columns = nT;
  }

  // Above it, run by run of columns that share their rows below the run, R (supernodes),
  // with Σ_RR gathered once per run instead of once per column. Two kinds of run:
  //  * nested: column c of the run holds the run's rows below c, then R (a variable block's
  //    columns, often with the next blocks'): with L_JJ unit lower, L_RJ below it and D_J,
  //      Σ_RJ = −Σ_RR L_RJ L_JJ⁻¹,   Σ_JJ = L_JJ⁻ᵀ (D_J⁻¹ L_JJ⁻¹ − L_RJᵀ Σ_RJ);
  //  * independent: every column holds only R (scalar variables that share no factor, such as
  //    the inverse depths of features seen by the same keyframes): L_JJ = I, and only the
  //    diagonal of Σ_JJ is in the pattern, Σ_jj = 1/d_j − L_Rjᵀ Σ_Rj.
  // Both are the block form of the column recursion below, with the same sums grouped.
  // Columns that fit neither fall back to the scalar recursion.
  lcol_.assign(n_, 0.0);
  w_.assign(n_, 0.0);
  auto count = [&](const InverseStep& step) {
    (step.kind == 0 ? selected_stats_.scalar_columns
                    : step.kind == 2 ? selected_stats_.independent_columns : selected_stats_.nested_columns) += step.nJ;
  };
  if (inverse_plan_.analysis == analysis_count_ && inverse_plan_.first_position == first_position) {
    for (const InverseStep& step : inverse_plan_.steps) {
      if (step.kind == 0) selectedInverseScalarColumn(step.j0);
      else runStep(step);
      count(step);
    }
  } else {
    // Work the steps out, and record them (valid once complete).
    inverse_plan_ = {};
    while (j >= first_position) {
      bool independent = false;
      const int j0 = runStart(j, first_position, &independent);
      const std::size_t copies_before = inverse_plan_.copies.size();
      int nR = 0;
      InverseStep step{j, 1, 0, 0, copies_before, copies_before};
      if (j0 < j && planRun(j0, j - j0 + 1, independent, &nR, inverse_plan_.copies)) {
        step = {j0, j - j0 + 1, nR, independent ? 2 : 1, copies_before, inverse_plan_.copies.size()};
        runStep(step);
      } else {
        inverse_plan_.copies.resize(copies_before);
        selectedInverseScalarColumn(j);
      }
      count(step);
      inverse_plan_.steps.push_back(step);
      j = step.j0 - 1;
    }
    inverse_plan_.analysis = analysis_count_;
    inverse_plan_.first_position = first_position;
  }
  selected_inverse_ready_ = true;
  selected_from_ = first_position;
}

void CholmodFactorization::denseTrailingInverse(int t, int nT) {
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const double* Lx = static_cast<const double*>(L->x);
  // Panels J of kPanel columns from the last: each a nested run whose rows R below it are the
  // rest of the block (every column of the block holds every row below it), with Σ_RR read in
  // place from Σ_TT, kept whole (both triangles, column-major) as the panels fill it.
  constexpr int kPanel = 16;
  const std::size_t ns = static_cast<std::size_t>(nT);
  dense_sigma_.resize(ns * ns);
  double* S = dense_sigma_.data();
  for (int j1 = nT; j1 > 0; j1 -= kPanel) {
    const int j0 = std::max(0, j1 - kPanel), nJ = j1 - j0, nR = nT - j1;
    const std::size_t nJs = static_cast<std::size_t>(nJ), nRs = static_cast<std::size_t>(nR);
    lrj_.resize(nRs * nJs);
    for (int c = 0; c < nJ; ++c) {  // rows j1.. of column j0 + c of L_TT (none for the last panel)
      const double* src = Lx + Lp[t + j0 + c] + (j1 - j0 - c);
      std::copy(src, src + nRs, lrj_.data() + static_cast<std::size_t>(c) * nRs);
    }
    srj_.resize(nRs * nJs);
    if (nR > 0) {  // W = Σ_RR L_RJ
      const std::size_t rr = static_cast<std::size_t>(j1) * ns + static_cast<std::size_t>(j1);
      detail::denseProduct(S + rr, nT, lrj_.data(), nR, srj_.data(), nR, nR, nR, nJ);
    }
    run_sigma_rj_.resize(nRs * nJs);
    run_sigma_jj_.resize(nJs * nJs);
    nestedRunInverse(t + j0, nJ, nR, srj_.data(), lrj_.data(), run_sigma_rj_.data(), run_sigma_jj_.data());
    for (std::size_t c = 0; c < nJs; ++c) {
      double* sc = S + (static_cast<std::size_t>(j0) + c) * ns;
      for (std::size_t u = 0; u < nJs; ++u) sc[static_cast<std::size_t>(j0) + u] = run_sigma_jj_[c * nJs + u];
      for (std::size_t r = 0; r < nRs; ++r) {
        const double v = run_sigma_rj_[c * nRs + r];
        sc[static_cast<std::size_t>(j1) + r] = v;                                      // Σ_RJ
        S[(static_cast<std::size_t>(j1) + r) * ns + static_cast<std::size_t>(j0) + c] = v;  // Σ_JR
      }
    }
  }
  for (int c = 0; c < nT; ++c) {
    const int p0 = Lp[t + c];
    const double* col = S + static_cast<std::size_t>(c) * ns;
    for (int i = c; i < nT; ++i) selected_[static_cast<std::size_t>(p0 + (i - c))] = col[i];
  }
}

void CholmodFactorization::selectedInverseScalarColumn(int j) {
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  const double* Lx = static_cast<const double*>(L->x);
  // lcol holds column j of L scattered (zero outside S_j), w the sums w_i; entries of w
  // outside S_j receive harmless garbage, which keeps the inner loop free of branches.
  double* lcol = lcol_.data();
  double* w = w_.data();
  const int p0 = Lp[j], p1 = Lp[j] + Lnz[j];
  for (int p = p0 + 1; p < p1; ++p) {
    lcol[Li[p]] = Lx[p];
    w[Li[p]] = 0.0;
  }
  // w_i = Σ_{k∈S_j} L_kj Σ_ik, reading each Σ_ik (i ≥ k) once from column k:
  // Σ_ik feeds w_i through L_kj and, for i > k, w_k through L_ij.
  for (int p = p0 + 1; p < p1; ++p) {
    const int k = Li[p];
    const double lkj = Lx[p];
    const int q0 = Lp[k], q1 = Lp[k] + Lnz[k];
    double wk = lkj * selected_[q0];  // diagonal Σ_kk
    for (int q = q0 + 1; q < q1; ++q) {
      const int i = Li[q];
      const double s = selected_[q];
      w[i] += lkj * s;
      wk += lcol[i] * s;
    }
    w[k] += wk;
  }
  double diag = 1.0 / Lx[p0];
  for (int p = p0 + 1; p < p1; ++p) {
    selected_[p] = -w[Li[p]];
    diag += Lx[p] * w[Li[p]];
  }
  selected_[p0] = diag;
  for (int p = p0 + 1; p < p1; ++p) lcol[Li[p]] = 0.0;
}

int CholmodFactorization::runStart(int j, int first_position, bool* independent) const {
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  // Nested: column j0 − 1 holds row j0 − 1 (its diagonal), then exactly the rows of column j0.
  int j0 = j;
  while (j0 - 1 >= first_position && Lnz[j0 - 1] == Lnz[j0] + 1 &&
         std::equal(Li + Lp[j0 - 1] + 1, Li + Lp[j0 - 1] + Lnz[j0 - 1], Li + Lp[j0]))
    --j0;
  *independent = false;
  if (j0 < j || Lnz[j] < 2) return j0;
  // Independent: column j0 − 1 holds its diagonal, then exactly the rows of column j below its
  // diagonal (all after j, so no row of the run).
  while (j0 - 1 >= first_position && Lnz[j0 - 1] == Lnz[j] &&
         std::equal(Li + Lp[j0 - 1] + 1, Li + Lp[j0 - 1] + Lnz[j0 - 1], Li + Lp[j] + 1))
    --j0;
  *independent = j0 < j;
  return j0;
}

bool CholmodFactorization::planRun(int j0, int nJ, bool independent, int* nR_out, std::vector<GatherCopy>& copies) {
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  // Where R starts in column j0: after the run's rows (nested), or after the diagonal.
  const int r0 = Lp[j0] + (independent ? 1 : nJ);
  const int nR = Lnz[j0] - (r0 - Lp[j0]);
  if (nR <= 0) return false;
  const int* R = Li + r0;
  // R as whole variable blocks: (index in R, natural block, its first position).
  segments_.clear();
  for (int r = 0; r < nR;) {
    const int rb = column_block_[perm_[R[r]]];
    const int pos = inverse_perm_[block_offset_[rb]];
    if (R[r] != pos || r + block_dim_[rb] > nR || R[r + block_dim_[rb] - 1] != pos + block_dim_[rb] - 1) return false;
    segments_.push_back({r, rb, pos});
    r += block_dim_[rb];
  }
  // Σ_RR, both triangles, from the columns already computed (a block's columns share their
  // structure below it, so column t of a block starts another block's rows t entries before its
  // first column does). Down each column of Σ_RR block after block, one copy for the blocks
  // whose rows follow each other in the column of Σ too: most blocks have 3 rows, and a copy
  // per block pair made the copies plan larger than Σ (8694 of 2.9 entries on the reference
  // window) and the loop over them most of the gather.
  const std::size_t first_copy = copies.size();
  for (std::size_t s1 = 0; s1 < segments_.size(); ++s1) {
    const Segment& c = segments_[s1];
    const int dc = block_dim_[c.block];
    for (int tc = 0; tc < dc; ++tc) {
      const int ic = c.index + tc;
      for (std::size_t s2 = s1; s2 < segments_.size(); ++s2) {
        const Segment& r = segments_[s2];
        const int start = (s1 == s2) ? 0 : blockPairStart(c.block, r.block);
        if (start < 0) return false;  // the caller drops the copies appended so far
        const int tr0 = (s1 == s2) ? tc : 0;
        const GatherCopy g{Lp[c.position + tc] + (start - tc) + tr0, ic * nR + r.index + tr0, (r.index + tr0) * nR + ic,
                           block_dim_[r.block] - tr0};
        if (copies.size() > first_copy) {
          GatherCopy& last = copies.back();
          if (last.src + last.length == g.src && last.dst_col + last.length == g.dst_col &&
              last.dst_row + last.length * nR == g.dst_row) {
            last.length += g.length;
            continue;
          }
        }
        copies.push_back(g);
      }
    }
  }
  *nR_out = nR;
  return true;
}

void CholmodFactorization::runStep(const InverseStep& step) {
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const double* Lx = static_cast<const double*>(L->x);
  const int j0 = step.j0, nJ = step.nJ, nR = step.nR;
  const bool independent = step.kind == 2;
  auto r_begin = [&](int c) { return Lp[j0 + c] + (independent ? 1 : nJ - c); };
  const std::size_t nRs = static_cast<std::size_t>(nR);
  srr_.resize(nRs * nRs);
  for (std::size_t q = step.copy_begin; q < step.copy_end; ++q) {
    const GatherCopy& g = inverse_plan_.copies[q];
    const double* src = selected_.data() + g.src;
    double* col = srr_.data() + g.dst_col;
    double* row = srr_.data() + g.dst_row;
    for (int t = 0; t < g.length; ++t) {
      col[t] = src[t];
      row[static_cast<std::size_t>(t) * nRs] = src[t];
    }
  }
  lrj_.resize(nRs * static_cast<std::size_t>(nJ));
  srj_.resize(nRs * static_cast<std::size_t>(nJ));
  Eigen::Map<Eigen::MatrixXd> Lrj(lrj_.data(), nR, nJ), Srj(srj_.data(), nR, nJ);
  for (int c = 0; c < nJ; ++c) std::memcpy(lrj_.data() + static_cast<std::size_t>(c) * nRs, Lx + r_begin(c), sizeof(double) * nRs);
  // W = Σ_RR L_RJ: a small dense product, faster by hand than by Eigen's packing (and the same
  // bits under every vector ISA).
  detail::denseProduct(srr_.data(), nR, lrj_.data(), nR, srj_.data(), nR, nR, nR, nJ);
  if (independent) {
    for (int c = 0; c < nJ; ++c) {
      const int p0 = Lp[j0 + c];
      selected_[p0] = 1.0 / Lx[p0] + Lrj.col(c).dot(Srj.col(c));
      double* out = selected_.data() + p0 + 1;
      for (int r = 0; r < nR; ++r) out[r] = -Srj(r, c);
    }
    return;
  }
  const std::size_t nJs = static_cast<std::size_t>(nJ);
  run_sigma_rj_.resize(nRs * nJs);
  run_sigma_jj_.resize(nJs * nJs);
  nestedRunInverse(j0, nJ, nR, srj_.data(), lrj_.data(), run_sigma_rj_.data(), run_sigma_jj_.data());
  for (int c = 0; c < nJ; ++c) {
    const int p0 = Lp[j0 + c];
    const double* sjj = run_sigma_jj_.data() + static_cast<std::size_t>(c) * nJs;
    for (int u = c; u < nJ; ++u) selected_[p0 + (u - c)] = sjj[u];
    const double* src = run_sigma_rj_.data() + static_cast<std::size_t>(c) * nRs;
    for (int r = 0; r < nR; ++r) selected_[p0 + (nJ - c) + r] = src[r];
  }
}

void CholmodFactorization::nestedRunInverse(int j0, int nJ, int nR, const double* W, const double* lrj, double* srj,
                                            double* sjj) {
  // With U = L_JJ⁻¹ (unit lower; column c of the run holds L_JJ(c.., c) from its diagonal on):
  //   Σ_RJ = −W U,   Σ_JJ = Uᵀ M with M = D⁻¹ U − L_RJᵀ Σ_RJ,
  // as small dense products (the terms with U's zeros above its diagonal add exact zeros).
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const double* Lx = static_cast<const double*>(L->x);
  const std::size_t nJs = static_cast<std::size_t>(nJ), nRs = static_cast<std::size_t>(nR);
  run_u_.resize(nJs * nJs);
  run_ut_.resize(nJs * nJs);
  run_scratch_.resize(nJs * nJs);
  unitLowerInverse(Lp, Lx, j0, nJ, run_u_.data(), run_ut_.data(), run_scratch_.data());
  detail::denseProduct(W, nR, run_ut_.data(), nJ, srj, nR, nR, nJ, nJ);
  for (std::size_t q = 0; q < nRs * nJs; ++q) srj[q] = -srj[q];
  // L_RJᵀ Σ_RJ, by the small product on L_RJᵀ laid out as rows.
  lrt_.resize(nJs * nRs);
  for (std::size_t c = 0; c < nJs; ++c)
    for (std::size_t r = 0; r < nRs; ++r) lrt_[r * nJs + c] = lrj[c * nRs + r];
  jj_product_.resize(nJs * nJs);
  detail::denseProduct(lrt_.data(), nJ, srj, nR, jj_product_.data(), nJ, nJ, nR, nJ);
  run_m_.resize(nJs * nJs);
  double* M = run_m_.data();
  for (std::size_t c = 0; c < nJs; ++c)
    for (std::size_t u = 0; u < nJs; ++u)
      M[c * nJs + u] = run_ut_[c * nJs + u] / Lx[Lp[j0 + static_cast<int>(u)]] - jj_product_[c * nJs + u];
  // Σ_JJ = Uᵀ M (A(i, k) = U_ki: the row-major U read column-major), then symmetrized.
  jj_.resize(nJs * nJs);
  detail::denseProduct(run_u_.data(), nJ, M, nJ, jj_.data(), nJ, nJ, nJ, nJ);
  for (std::size_t c = 0; c < nJs; ++c)
    for (std::size_t u = c; u < nJs; ++u) sjj[c * nJs + u] = sjj[u * nJs + c] = 0.5 * (jj_[c * nJs + u] + jj_[u * nJs + c]);
}

long CholmodFactorization::find(int i, int j) const {
  if (!cholmod_->L || i < 0 || j < 0 || i >= n_ || j >= n_) return -1;
  int pi = inverse_perm_[i], pj = inverse_perm_[j];
  if (pi < pj) std::swap(pi, pj);  // row pi ≥ column pj
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  const int* begin = Li + Lp[pj];
  const int* end = begin + Lnz[pj];
  const int* it = std::lower_bound(begin, end, pi);
  if (it == end || *it != pi) return -1;
  return static_cast<long>(it - Li);
}

double CholmodFactorization::selectedInverse(int i, int j) const {
  if (!selected_inverse_ready_)
    throw std::logic_error("CholmodFactorization: call computeSelectedInverse() first");
  const long p = find(i, j);
  if (p >= 0 && std::min(inverse_perm_[i], inverse_perm_[j]) < selected_from_)
    throw std::out_of_range("CholmodFactorization: entry (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") precedes the computed part of the inverse");
  if (p < 0)
    throw std::out_of_range("CholmodFactorization: entry (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") is outside the pattern of L");
  return selected_[p];
}

void CholmodFactorization::buildBlockRows() const {
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  const int nb = static_cast<int>(block_dim_.size());
  block_rows_.assign(nb, {});
  for (int c = 0; c < nb; ++c) {
    const int pc = inverse_perm_[block_offset_[c]];
    int last = -1;
    for (int q = 0; q < Lnz[pc]; ++q) {
      const int r = column_block_[perm_[Li[Lp[pc] + q]]];
      if (r != last) block_rows_[c].emplace_back(r, q);
      last = r;
    }
    std::sort(block_rows_[c].begin(), block_rows_[c].end());
  }
  // A dense table of the same, for windows small enough (nb ≤ 1024: at most 4 MB).
  block_pair_table_.clear();
  if (nb <= 1024) {
    block_pair_table_.assign(static_cast<std::size_t>(nb) * nb, -1);
    for (int c = 0; c < nb; ++c)
      for (const auto& [r, q] : block_rows_[c]) block_pair_table_[static_cast<std::size_t>(c) * nb + r] = q;
  }
  block_rows_ready_ = true;
}

void CholmodFactorization::selectedInverseJointBlock(const int* blocks, int count, double* out) const {
  if (!selected_inverse_ready_)
    throw std::logic_error("CholmodFactorization: call computeSelectedInverse() first");
  if (!block_rows_ready_) buildBlockRows();
  const int* Lp = static_cast<const int*>(cholmod_->L->p);
  int d = 0;
  for (int a = 0; a < count; ++a) d += block_dim_[blocks[a]];
  for (int a = 0, oa = 0; a < count; oa += block_dim_[blocks[a]], ++a) {
    const int ba = blocks[a], da = block_dim_[ba];
    const int pa = inverse_perm_[block_offset_[ba]];
    if (pa < selected_from_)
      throw std::out_of_range("CholmodFactorization: block outside the computed part of the inverse");
    // The diagonal block: column t of the block holds rows t.. of it (lower triangle).
    for (int t = 0; t < da; ++t) {
      const double* col = selected_.data() + Lp[pa + t];
      for (int u = t; u < da; ++u) out[(oa + u) + (oa + t) * d] = col[u - t];
    }
    for (int b = a + 1, ob = oa + da; b < count; ob += block_dim_[blocks[b]], ++b) {
      const int bb = blocks[b], db = block_dim_[bb];
      const int pb = inverse_perm_[block_offset_[bb]];
      // Σ_ba (rows of b, columns of a: below the diagonal of out) is stored in the columns of
      // the block eliminated first, in the rows of the other; a block's columns share their
      // structure below it, so column t of a block starts the other block's rows t entries
      // before its first column does.
      const bool a_first = pa < pb;
      const int start = a_first ? blockPairStart(ba, bb) : blockPairStart(bb, ba);
      if (start < 0) throw std::out_of_range("CholmodFactorization: block pair outside the pattern of L");
      if (a_first) {
        for (int t = 0; t < da; ++t) {
          const double* col = selected_.data() + Lp[pa + t] + (start - t);  // Σ(b_u, a_t)
          for (int u = 0; u < db; ++u) out[(ob + u) + (oa + t) * d] = col[u];
        }
      } else {
        for (int t = 0; t < db; ++t) {
          const double* col = selected_.data() + Lp[pb + t] + (start - t);  // Σ(a_u, b_t)
          for (int u = 0; u < da; ++u) out[(ob + t) + (oa + u) * d] = col[u];
        }
      }
    }
  }
}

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

void CholmodFactorization::sortFormBlocks(const int* blocks, int count, int* order, int* position, int* dims,
                                          int* start) const {
  // Insertion sort: a factor has a few blocks.
  for (int a = 0; a < count; ++a) {
    const int p = inverse_perm_[block_offset_[blocks[a]]];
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
      if (s < 0) throw std::out_of_range("CholmodFactorization: block pair outside the pattern of L");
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

void CholmodFactorization::selectedInverseRowForms(const int* blocks, int count, const double* const* A, int m,
                                                   double* out) const {
  if (!selected_inverse_ready_)
    throw std::logic_error("CholmodFactorization: call computeSelectedInverse() first");
  if (!block_rows_ready_) buildBlockRows();
  // Scratch buffers that grow to the largest factor (a marginalization prior can have dozens
  // of blocks).
  const std::size_t nc = static_cast<std::size_t>(count);
  if (form_order_.size() < nc) form_order_.resize(nc), form_position_.resize(nc), form_dims_.resize(nc), form_A_.resize(nc);
  if (form_start_.size() < nc * nc) form_start_.resize(nc * nc);
  int* order = form_order_.data();
  int* position = form_position_.data();
  sortFormBlocks(blocks, count, order, position, form_dims_.data(), form_start_.data());
  if (count > 0 && position[0] < selected_from_)
    throw std::out_of_range("CholmodFactorization: block outside the computed part of the inverse");
  for (int a = 0; a < count; ++a) form_A_[static_cast<std::size_t>(a)] = A[order[a]];
  sortedRowForms(selected_.data(), static_cast<const int*>(cholmod_->L->p), position, form_dims_.data(),
                 form_start_.data(), form_A_.data(), count, m, out, form_work_);
}

void CholmodFactorization::factorRowForms(const SparseLinearSystem& system, double* h) const {
  if (!selected_inverse_ready_)
    throw std::logic_error("CholmodFactorization: call computeSelectedInverse() first");
  if (system.dimension() != n_ || system.numBlocks() != static_cast<int>(block_dim_.size()))
    throw std::invalid_argument("CholmodFactorization::factorRowForms: not the analyzed system");
  if (!block_rows_ready_) buildBlockRows();
  RowFormPlan& plan = form_plan_;
  if (plan.system != &system || plan.analysis != analysis_count_ ||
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
    plan.analysis = analysis_count_;
  }
  const int* Lp = static_cast<const int*>(cholmod_->L->p);
  const std::vector<int>& begin = plan.factor_block_begin;
  const int nf = static_cast<int>(begin.size()) - 1;
  for (int i = 0; i < nf; ++i) {
    const LinearizedFactor& lin = system.linearizedFactor(i);
    if (!lin.valid) continue;
    const int b0 = begin[i], count = begin[i + 1] - b0;
    if (count > 0 && plan.position[b0] < selected_from_)
      throw std::out_of_range("CholmodFactorization: block outside the computed part of the inverse");
    if (form_A_.size() < static_cast<std::size_t>(count)) form_A_.resize(static_cast<std::size_t>(count));
    for (int a = 0; a < count; ++a) form_A_[static_cast<std::size_t>(a)] = lin.A[plan.order[b0 + a]].data();
    sortedRowForms(selected_.data(), Lp, plan.position.data() + b0, plan.dims.data() + b0,
                   plan.start.data() + plan.start_begin[i], form_A_.data(), count, static_cast<int>(lin.b.size()),
                   h + system.factorRowOffset(i), form_work_);
  }
}

void CholmodFactorization::selectedInverseFactorGram(const int* blocks, int count, const double* const* A, int m,
                                                     double* out) const {
  int d = 0;
  for (int a = 0; a < count; ++a) d += block_dim_[blocks[a]];
  const std::size_t ds = static_cast<std::size_t>(d), ms = static_cast<std::size_t>(m);
  gram_sigma_.resize(ds * ds);
  selectedInverseJointBlock(blocks, count, gram_sigma_.data());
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

bool CholmodFactorization::selectedInverseHasBlockPair(int a, int b) const {
  if (!selected_inverse_ready_) return false;
  if (!block_rows_ready_) buildBlockRows();
  const int pa = inverse_perm_[block_offset_[a]], pb = inverse_perm_[block_offset_[b]];
  if (std::min(pa, pb) < selected_from_) return false;
  return a == b || (pa < pb ? blockPairStart(a, b) : blockPairStart(b, a)) >= 0;
}

void CholmodFactorization::selectedInverseMultiply(std::span<const int> from, std::span<const int> to, const double* x,
                                                   double* y) const {
  if (!selected_inverse_ready_)
    throw std::logic_error("CholmodFactorization: call computeSelectedInverse() first");
  if (!block_rows_ready_) buildBlockRows();
  const int* Lp = static_cast<const int*>(cholmod_->L->p);
  const double* sel = selected_.data();
  for (int a : from) {
    const int da = block_dim_[a], pa = inverse_perm_[block_offset_[a]];
    const double* xa = x + block_offset_[a];
    for (int b : to) {
      const int db = block_dim_[b], pb = inverse_perm_[block_offset_[b]];
      if (std::min(pa, pb) < selected_from_)
        throw std::out_of_range("CholmodFactorization: block outside the computed part of the inverse");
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
      if (start < 0) throw std::out_of_range("CholmodFactorization: block pair outside the pattern of L");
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

long CholmodFactorization::factorNonZeros() const {
  if (!cholmod_->L) return 0;
  const int* Lnz = static_cast<const int*>(cholmod_->L->nz);
  long total = 0;
  for (int j = 0; j < n_; ++j) total += Lnz[j];
  return total;
}

double CholmodFactorization::logDeterminant() const {
  if (!factorized_) throw std::logic_error("CholmodFactorization: not factorized");
  const int* Lp = static_cast<const int*>(cholmod_->L->p);
  const double* Lx = static_cast<const double*>(cholmod_->L->x);
  double s = 0.0;
  for (int j = 0; j < n_; ++j) s += std::log(Lx[Lp[j]]);
  return s;
}

}  // namespace imgiv
