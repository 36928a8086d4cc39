// CholmodFactorization's CHOLMOD wrapper: the block CAMD ordering and symbolic analysis (reused
// while the block shape holds), the numeric LDLᵀ factorization with its rank-deficiency
// report, and the solves.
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

#include "interleaved_kernels.h"

namespace imgiv {

// The CHOLMOD workspace and the simplicial LDLᵀ factor.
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

}  // namespace

CholmodFactorization::CholmodFactorization(double pivot_tolerance)
    : cholmod_(std::make_unique<Cholmod>()), pivot_tolerance_(pivot_tolerance) {}

CholmodFactorization::~CholmodFactorization() = default;

void CholmodFactorization::release() {
  if (cholmod_->L) cholmod_free_factor(&cholmod_->L, &cholmod_->common);
  factorized_ = false;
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
  factorized_ = false;
  factorized_system_ = nullptr;
  ++factorization_count_;  // whatever was read from the factor before is of another one now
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

CholmodFactorization::FactorColumns CholmodFactorization::factorColumns() const {
  if (!factorized_) throw std::logic_error("CholmodFactorization::factorColumns: not factorized");
  const cholmod_factor* L = cholmod_->L;
  return {n_, static_cast<const int*>(L->p), static_cast<const int*>(L->i), static_cast<const int*>(L->nz),
          static_cast<const double*>(L->x), L->nzmax};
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
