#include "imgiv/core/schur_marginalization.h"

#include <algorithm>
#include <set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "imgiv/core/sparse_linear_system.h"

namespace imgiv {

std::vector<FactorHandle> factorsTouching(const FactorGraph& graph, const std::vector<Key>& keys) {
  // A sorted vector (the wanted keys are a handful) and the slots walked directly: the
  // estimator calls this for every landmark it drops, over the whole window's graph.
  std::vector<Key> wanted(keys);
  std::sort(wanted.begin(), wanted.end());
  std::vector<FactorHandle> out;
  const auto& slots = graph.slots();
  for (FactorHandle h = 0; h < slots.size(); ++h) {
    if (!slots[h]) continue;
    for (Key k : slots[h]->keys())
      if (std::binary_search(wanted.begin(), wanted.end(), k)) {
        out.push_back(h);
        break;
      }
  }
  return out;
}

MarginalizationResult marginalize(const FactorGraph& graph, const Values& values,
                                  const std::vector<FactorHandle>& handles,
                                  const std::vector<Key>& marginalized, double eigenvalue_tolerance) {
  SparseLinearSystem system(graph, values, handles);
  system.linearize(values);
  const Eigen::MatrixXd H = system.denseHessian();
  const Eigen::VectorXd& g = system.gradient();

  const std::set<Key> m_set(marginalized.begin(), marginalized.end());
  std::vector<int> m_cols, s_cols;
  std::vector<Key> kept;
  for (int b = 0; b < system.numBlocks(); ++b) {
    const bool is_m = m_set.count(system.keys()[b]) != 0;
    if (!is_m) kept.push_back(system.keys()[b]);
    for (int d = 0; d < system.blockDim(b); ++d)
      (is_m ? m_cols : s_cols).push_back(system.blockOffset(b) + d);
  }
  auto sub = [&](const std::vector<int>& r, const std::vector<int>& c) {
    Eigen::MatrixXd out(r.size(), c.size());
    for (std::size_t i = 0; i < r.size(); ++i)
      for (std::size_t j = 0; j < c.size(); ++j) out(i, j) = H(r[i], c[j]);
    return out;
  };
  auto subv = [&](const std::vector<int>& r) {
    Eigen::VectorXd out(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) out[i] = g[r[i]];
    return out;
  };

  MarginalizationResult result;
  if (s_cols.empty()) return result;
  const Eigen::MatrixXd Hmm = sub(m_cols, m_cols), Hms = sub(m_cols, s_cols), Hss = sub(s_cols, s_cols);
  const Eigen::VectorXd gm = subv(m_cols), gs = subv(s_cols);

  // H_MM⁻¹ by eigen-decomposition, inverting only its informative directions.
  Eigen::MatrixXd Hmm_inv = Eigen::MatrixXd::Zero(Hmm.rows(), Hmm.cols());
  if (Hmm.rows() > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (Hmm + Hmm.transpose()));
    const double tol = eigenvalue_tolerance * std::max(eig.eigenvalues().maxCoeff(), 0.0);
    const Eigen::VectorXd inv = eig.eigenvalues().unaryExpr([&](double l) { return l > tol ? 1.0 / l : 0.0; });
    Hmm_inv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  }
  result.hessian = Hss - Hms.transpose() * Hmm_inv * Hms;
  result.hessian = 0.5 * (result.hessian + result.hessian.transpose());
  result.gradient = gs - Hms.transpose() * Hmm_inv * gm;

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(result.hessian);
  const double tol = eigenvalue_tolerance * std::max(eig.eigenvalues().maxCoeff(), 0.0);
  std::vector<int> keep;
  for (int i = 0; i < eig.eigenvalues().size(); ++i)
    if (eig.eigenvalues()[i] > tol) keep.push_back(i);
  result.dropped_directions = static_cast<int>(eig.eigenvalues().size() - keep.size());
  Eigen::MatrixXd R(keep.size(), s_cols.size());
  Eigen::VectorXd r0(keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i) {
    const double l = eig.eigenvalues()[keep[i]];
    const Eigen::VectorXd v = eig.eigenvectors().col(keep[i]);
    R.row(i) = std::sqrt(l) * v.transpose();
    r0[i] = v.dot(result.gradient) / std::sqrt(l);
  }
  if (keep.empty()) return result;
  result.prior = std::make_shared<LinearPriorFactor>(kept, values, R, r0);
  return result;
}

}  // namespace imgiv
