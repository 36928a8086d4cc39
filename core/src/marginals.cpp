#include "imgiv/core/marginals.h"

#include <algorithm>
#include <stdexcept>

namespace imgiv {

Marginals::Marginals(const FactorGraph& graph, const Values& values,
                     const OrderingConstraints& constraints)
    : owned_system_(std::make_unique<SparseLinearSystem>(graph, values)),
      owned_factorization_(std::make_unique<CholmodFactorization>()),
      owned_selected_(std::make_unique<SelectedInverse>(*owned_factorization_)),
      system_(owned_system_.get()),
      factorization_(owned_factorization_.get()),
      selected_(owned_selected_.get()) {
  owned_system_->linearize(values);
  owned_factorization_->analyze(*owned_system_, constraints);
  owned_factorization_->factorize(*owned_system_);
}

Marginals::Marginals(const SparseLinearSystem& system, SelectedInverse& selected_inverse)
    : system_(&system), factorization_(&selected_inverse.factorization()), selected_(&selected_inverse) {
  if (!factorization_->factorized())
    throw std::logic_error("Marginals: the factorization has not been computed");
}

Marginals::Marginals(const SparseLinearSystem& system, const CholmodFactorization& factorization)
    : owned_selected_(std::make_unique<SelectedInverse>(factorization)),
      system_(&system),
      factorization_(&factorization),
      selected_(owned_selected_.get()) {
  if (!factorization.factorized())
    throw std::logic_error("Marginals: the factorization has not been computed");
}

void Marginals::ensureSelectedInverse(int first_position) const {
  // The Takahashi recursion runs from the last eliminated column down: the entries of the
  // columns eliminated at or after first_position need only that part of it. The estimator
  // asks for the newest keyframe's block, ordered last, before (or instead of) the leverages.
  if (!selected_->ready() || selected_->from() > first_position) selected_->compute(first_position);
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
    for (int b = 0; b <= a && in_pattern; ++b) in_pattern = selected_->inPattern(cols[a], cols[b]);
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
      for (int b = 0; b <= a; ++b) S(a, b) = S(b, a) = selected_->entry(cols[a], cols[b]);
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

Eigen::VectorXd Marginals::leverages() const {
  // h_m = a_mᵀ Σ_ff a_m, Σ_ff the joint selected inverse of the row's factor's variables and
  // a_m the row of the factor's stacked Jacobian, all rows of a factor in one pass over Σ_ff.
  ensureSelectedInverse(0);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(system_->rows());
  selected_->factorRowForms(*system_, h.data());
  return h;
}

int Marginals::firstPositionOf(std::span<const int> blocks) const {
  // A block's columns are eliminated one after the other, its first column first.
  int first = system_->dimension();
  for (int b : blocks) first = std::min(first, factorization_->eliminationPosition(system_->blockOffset(b)));
  return first;
}

void Marginals::factorHatBlock(int factor, double* out) const {
  const LinearizedFactor& lin = system_->linearizedFactor(factor);
  if (!lin.valid) throw std::invalid_argument("Marginals::factorHatBlock: the factor could not be evaluated");
  const std::span<const int> blocks = system_->factorBlocks(factor);
  ensureSelectedInverse(firstPositionOf(blocks));
  std::vector<const double*> A;
  A.reserve(lin.A.size());
  for (const Eigen::MatrixXd& Aa : lin.A) A.push_back(Aa.data());
  selected_->factorGram(blocks.data(), static_cast<int>(blocks.size()), A.data(), static_cast<int>(lin.b.size()),
                        out);
}

Eigen::MatrixXd Marginals::factorHatBlock(int factor) const {
  const int m = static_cast<int>(system_->linearizedFactor(factor).b.size());
  Eigen::MatrixXd out(m, m);
  factorHatBlock(factor, out.data());
  return out;
}

bool Marginals::hasCovarianceBlock(int a, int b) const {
  const int pair[2] = {a, b};
  ensureSelectedInverse(firstPositionOf(pair));
  return selected_->hasBlockPair(a, b);
}

void Marginals::addCovarianceTimes(std::span<const int> from, std::span<const int> to, const double* x,
                                   double* y) const {
  ensureSelectedInverse(std::min(firstPositionOf(from), firstPositionOf(to)));
  selected_->multiply(from, to, x, y);
}

}  // namespace imgiv
