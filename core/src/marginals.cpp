#include "imgiv/core/marginals.h"

namespace imgiv {

Marginals::Marginals(const FactorGraph& graph, const Values& values,
                     const OrderingConstraints& constraints)
    : owned_system_(std::make_unique<SparseLinearSystem>(graph, values)),
      owned_factorization_(std::make_unique<CholmodFactorization>()),
      system_(owned_system_.get()),
      factorization_(owned_factorization_.get()) {
  owned_system_->linearize(values);
  owned_factorization_->analyze(*owned_system_, constraints);
  owned_factorization_->factorize(*owned_system_);
}

Marginals::Marginals(const SparseLinearSystem& system, CholmodFactorization& factorization)
    : system_(&system), factorization_(&factorization) {
  if (!factorization.factorized())
    throw std::logic_error("Marginals: the factorization has not been computed");
}

void Marginals::ensureSelectedInverse(int first_position) const {
  // The Takahashi recursion runs from the last eliminated column down: the entries of the
  // columns eliminated at or after first_position need only that part of it. The estimator
  // asks for the newest keyframe's block, ordered last, before (or instead of) the leverages.
  if (!factorization_->hasSelectedInverse() || factorization_->selectedInverseFrom() > first_position)
    factorization_->computeSelectedInverse(first_position);
}

std::vector<int> Marginals::columnsOf(const std::vector<Key>& keys) const {
  std::vector<int> cols;
  for (Key k : keys) {
    const int b = system_->blockIndex(k);
    for (int d = 0; d < system_->blockDim(b); ++d) cols.push_back(system_->blockOffset(b) + d);
  }
  return cols;
}

Eigen::MatrixXd Marginals::marginalCovariance(Key key) const {
  return jointMarginalCovariance({key});
}

Eigen::MatrixXd Marginals::jointMarginalCovariance(const std::vector<Key>& keys) const {
  const std::vector<int> cols = columnsOf(keys);
  const int m = static_cast<int>(cols.size());
  bool in_pattern = true;
  for (int a = 0; a < m && in_pattern; ++a)
    for (int b = 0; b <= a && in_pattern; ++b) in_pattern = factorization_->inPattern(cols[a], cols[b]);
  Eigen::MatrixXd S(m, m);
  if (in_pattern) {
    // The first elimination position among the columns: the recursion is needed from there on.
    const std::vector<int>& perm = factorization_->permutation();
    std::vector<char> wanted(system_->dimension(), 0);
    for (int c : cols) wanted[c] = 1;
    int first = static_cast<int>(perm.size());
    for (int k = 0; k < static_cast<int>(perm.size()); ++k)
      if (wanted[perm[k]]) {
        first = k;
        break;
      }
    ensureSelectedInverse(first);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) S(a, b) = S(b, a) = factorization_->selectedInverse(cols[a], cols[b]);
    return S;
  }
  // Blocks outside the pattern of L: columns of H⁻¹ by solves with unit vectors.
  Eigen::VectorXd e(system_->dimension());
  for (int b = 0; b < m; ++b) {
    e.setZero();
    e[cols[b]] = 1.0;
    factorization_->solveInPlace(e);
    for (int a = 0; a < m; ++a) S(a, b) = e[cols[a]];
  }
  return 0.5 * (S + S.transpose());
}

Eigen::MatrixXd Marginals::hatRows(const Eigen::MatrixXd& G) const {
  if (G.cols() != system_->dimension())
    throw std::invalid_argument("Marginals::hatRows: G must have dimension() columns");
  // K = (A H⁻¹ Gᵀ)ᵀ, H symmetric: q solves and one product with A.
  return system_->applyJacobianToColumns(factorization_->solve(Eigen::MatrixXd(G.transpose()))).transpose();
}

namespace {

// h[r] += a_{r,a}ᵀ Σ_ab a_{r,b} (times 2 off the diagonal) for the m rows of one factor;
// M > 0 fixes the row count at compile time (the common 1- and 2-row factors).
template <int M>
void accumulateLeverages(int m_runtime, const double* Aa, int da, const double* Ab, int db,
                         const double* const* columns, bool transposed, bool diagonal, double* h) {
  const int m = M > 0 ? M : m_runtime;
  if (diagonal) {
    for (int jb = 0; jb < da; ++jb) {
      const double* col = columns[jb];  // Σ_aa(ia, jb), ia ≥ jb
      for (int r = 0; r < m; ++r) {
        const double ar = Aa[r + jb * m];
        double t = 0.5 * col[jb] * ar;
        for (int ia = jb + 1; ia < da; ++ia) t += col[ia] * Aa[r + ia * m];
        h[r] += 2.0 * t * ar;
      }
    }
    return;
  }
  for (int jb = 0; jb < db; ++jb)
    for (int r = 0; r < m; ++r) {
      double t = 0.0;
      if (transposed)
        for (int ia = 0; ia < da; ++ia) t += columns[ia][jb] * Aa[r + ia * m];
      else
        for (int ia = 0; ia < da; ++ia) t += columns[jb][ia] * Aa[r + ia * m];
      h[r] += 2.0 * t * Ab[r + jb * m];
    }
}

}  // namespace

Eigen::VectorXd Marginals::leverages() const {
  // h_m = Σ_a a_{m,a}ᵀ Σ_aa a_{m,a} + 2 Σ_{a<b} a_{m,a}ᵀ Σ_ab a_{m,b} over the blocks of the
  // row's factor, reading each Σ_ab in place from the selected inverse (no gather, no copy).
  ensureSelectedInverse(0);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(system_->rows());
  const auto& handles = system_->factorHandles();
  std::vector<const double*> columns;
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const LinearizedFactor& lin = system_->linearizedFactor(static_cast<int>(i));
    if (!lin.valid) continue;
    const std::vector<int>& blocks = system_->factorBlocks(static_cast<int>(i));
    const int m = static_cast<int>(lin.b.size());
    double* hi = h.data() + system_->factorRowOffset(static_cast<int>(i));
    for (std::size_t a = 0; a < blocks.size(); ++a) {
      const int da = system_->blockDim(blocks[a]);
      for (std::size_t b = a; b < blocks.size(); ++b) {
        const int db = system_->blockDim(blocks[b]);
        columns.resize(std::max(da, db));
        const bool transposed = factorization_->selectedInverseBlockPairColumns(blocks[a], blocks[b], columns.data());
        const double* Aa = lin.A[a].data();
        const double* Ab = lin.A[b].data();
        switch (m) {
          case 1: accumulateLeverages<1>(m, Aa, da, Ab, db, columns.data(), transposed, a == b, hi); break;
          case 2: accumulateLeverages<2>(m, Aa, da, Ab, db, columns.data(), transposed, a == b, hi); break;
          default: accumulateLeverages<0>(m, Aa, da, Ab, db, columns.data(), transposed, a == b, hi); break;
        }
      }
    }
  }
  return h;
}

}  // namespace imgiv
