#include "imgiv/core/cholmod_factorization.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include <camd.h>
#include <cholmod.h>

namespace imgiv {

struct CholmodFactorization::Cholmod {
  cholmod_common common;
  cholmod_factor* L = nullptr;
  Cholmod() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SIMPLICIAL;  // explicit columns for the Takahashi recursion
    common.final_ll = 0;                     // keep L D Lᵀ
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_GIVEN;  // our block-level CAMD ordering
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

// A cholmod_sparse view of the system's upper triangle (no copy).
cholmod_sparse wrapUpper(const SparseLinearSystem& system, const double* values) {
  cholmod_sparse A;
  std::memset(&A, 0, sizeof(A));
  A.nrow = A.ncol = static_cast<size_t>(system.dimension());
  A.nzmax = system.rowIndices().size();
  A.p = const_cast<int*>(system.columnPointers().data());
  A.i = const_cast<int*>(system.rowIndices().data());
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
  selected_inverse_ready_ = false;
}

bool CholmodFactorization::prepare(const SparseLinearSystem& system,
                                   const OrderingConstraints& constraints) {
  std::vector<int> groups;
  groups.reserve(system.numBlocks());
  for (Key k : system.keys()) groups.push_back(constraints.groupOf(k));
  if (cholmod_->L && analyzed_keys_ == system.keys() && analyzed_groups_ == groups &&
      analyzed_neighbors_ == system.blockNeighbors()) {
    std::vector<int> dims(system.numBlocks());
    for (int b = 0; b < system.numBlocks(); ++b) dims[b] = system.blockDim(b);
    if (dims == analyzed_dims_) return false;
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
  std::vector<int> groups(nb);
  for (int b = 0; b < nb; ++b) groups[b] = constraints.groupOf(system.keys()[b]);
  std::map<int, int> group_rank;
  for (int g : groups) group_rank.emplace(g, 0);
  int rank = 0;
  for (auto& entry : group_rank) entry.second = rank++;
  std::vector<int> C(nb), Ap(nb + 1, 0), Ai, P(nb);
  Ai.reserve(1);  // CAMD wants a valid pointer even for a graph without edges
  for (int b = 0; b < nb; ++b) C[b] = group_rank[groups[b]];
  for (int b = 0; b < nb; ++b) {
    const auto& nbrs = system.blockNeighbors()[b];
    Ai.insert(Ai.end(), nbrs.begin(), nbrs.end());
    Ap[b + 1] = static_cast<int>(Ai.size());
  }
  if (nb > 0) {
    double control[CAMD_CONTROL], info[CAMD_INFO];
    camd_defaults(control);
    const int status = camd_order(nb, Ap.data(), Ai.data(), P.data(),
                                  control, info, group_rank.size() > 1 ? C.data() : nullptr);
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

  cholmod_sparse A = wrapUpper(system, system.hessianValues().data());
  cholmod_->L = cholmod_analyze_p(&A, perm_.data(), nullptr, 0, &cholmod_->common);
  if (cholmod_->L == nullptr)
    throw std::runtime_error("CholmodFactorization: cholmod_analyze_p failed, status " +
                             std::to_string(cholmod_->common.status));
  ++analysis_count_;
  analyzed_keys_ = system.keys();
  analyzed_neighbors_ = system.blockNeighbors();
  analyzed_groups_ = groups;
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
  factorized_ = false;
  selected_inverse_ready_ = false;
  cholmod_sparse A = wrapUpper(system, x.data());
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
  Eigen::MatrixXd X = B;
  for (int c = 0; c < X.cols(); ++c) solveInPlace(X.col(c));
  return X;
}

void CholmodFactorization::computeSelectedInverse() {
  if (!factorized_) throw std::logic_error("CholmodFactorization: not factorized");
  const cholmod_factor* L = cholmod_->L;
  const int* Lp = static_cast<const int*>(L->p);
  const int* Li = static_cast<const int*>(L->i);
  const int* Lnz = static_cast<const int*>(L->nz);
  const double* Lx = static_cast<const double*>(L->x);
  selected_.assign(L->nzmax, 0.0);
  std::vector<int> mark(n_, -1);
  std::vector<double> lcol(n_, 0.0), w(n_, 0.0);
  for (int j = n_ - 1; j >= 0; --j) {
    const int p0 = Lp[j], p1 = Lp[j] + Lnz[j];
    for (int p = p0 + 1; p < p1; ++p) {
      mark[Li[p]] = j;
      lcol[Li[p]] = Lx[p];
      w[Li[p]] = 0.0;
    }
    // w_i = Σ_{k∈S_j} L_kj Σ_ik, reading each Σ_ik (i ≥ k) once from column k.
    for (int p = p0 + 1; p < p1; ++p) {
      const int k = Li[p];
      const double lkj = Lx[p];
      for (int q = Lp[k]; q < Lp[k] + Lnz[k]; ++q) {
        const int i = Li[q];
        if (mark[i] != j) continue;
        const double s = selected_[q];
        w[i] += lkj * s;
        if (i != k) w[k] += lcol[i] * s;
      }
    }
    double diag = 1.0 / Lx[p0];
    for (int p = p0 + 1; p < p1; ++p) {
      selected_[p] = -w[Li[p]];
      diag += Lx[p] * w[Li[p]];
    }
    selected_[p0] = diag;
  }
  selected_inverse_ready_ = true;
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
  if (p < 0)
    throw std::out_of_range("CholmodFactorization: entry (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") is outside the pattern of L");
  return selected_[p];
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
