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
  owned_factorization_->computeSelectedInverse();
}

Marginals::Marginals(const SparseLinearSystem& system, CholmodFactorization& factorization)
    : system_(&system), factorization_(&factorization) {
  if (!factorization.factorized())
    throw std::logic_error("Marginals: the factorization has not been computed");
  if (!factorization.hasSelectedInverse()) factorization.computeSelectedInverse();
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
  Eigen::MatrixXd K(G.rows(), system_->rows());
  Eigen::VectorXd u(system_->dimension());
  for (int q = 0; q < G.rows(); ++q) {
    u = G.row(q).transpose();
    factorization_->solveInPlace(u);  // H⁻¹ g_q (H symmetric)
    K.row(q) = system_->applyJacobian(u).transpose();
  }
  return K;
}

Eigen::VectorXd Marginals::leverages() const {
  Eigen::VectorXd h = Eigen::VectorXd::Zero(system_->rows());
  const auto& handles = system_->factorHandles();
  Eigen::MatrixXd S, Aw;
  std::vector<int> cols;
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const LinearizedFactor& lin = system_->linearizedFactor(static_cast<int>(i));
    if (!lin.valid) continue;
    const Factor& f = *system_->graph().at(handles[i]);
    cols.clear();
    for (Key k : f.keys()) {
      const int b = system_->blockIndex(k);
      for (int d = 0; d < system_->blockDim(b); ++d) cols.push_back(system_->blockOffset(b) + d);
    }
    const int m = static_cast<int>(cols.size());
    S.resize(m, m);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) S(a, b) = S(b, a) = factorization_->selectedInverse(cols[a], cols[b]);
    Aw.resize(f.dim(), m);
    int c = 0;
    for (const Eigen::MatrixXd& A : lin.A) {
      Aw.middleCols(c, A.cols()) = A;
      c += static_cast<int>(A.cols());
    }
    const int r0 = system_->factorRowOffset(static_cast<int>(i));
    h.segment(r0, f.dim()) = (Aw * S).cwiseProduct(Aw).rowwise().sum();
  }
  return h;
}

}  // namespace imgiv
