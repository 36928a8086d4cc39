#include "imgiv/core/schur_marginalization.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <set>
#include <vector>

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

namespace {
// trace((L Lᵀ)⁻¹) = ‖L⁻¹‖_F² for the lower Cholesky factor held in the lower triangle of llt:
// column j of L⁻¹ by forward substitution from row j (its entries above j vanish), ≈ n³/6
// multiply-adds, a third of a dense triangular solve against the identity.
double traceOfInverse(const Eigen::MatrixXd& llt) {
  const int n = static_cast<int>(llt.rows());
  std::vector<double> x(static_cast<std::size_t>(n));
  double trace = 0.0;
  for (int j = 0; j < n; ++j) {
    std::fill(x.begin() + j, x.end(), 0.0);
    x[j] = 1.0;
    for (int k = j; k < n; ++k) {
      const double* col = llt.data() + static_cast<std::ptrdiff_t>(k) * n;
      const double xk = x[k] / col[k];
      x[k] = xk;
      trace += xk * xk;
      for (int i = k + 1; i < n; ++i) x[i] -= col[i] * xk;
    }
  }
  return trace;
}

// True when the Cholesky factorization of the symmetric H succeeded and certifies every
// eigenvalue above tol · λ_max: for SPD H, λ_min = 1/‖H⁻¹‖₂ ≥ 1/trace(H⁻¹) and λ_max ≤ ‖H‖_F,
// so 1/trace(H⁻¹) > tol · ‖H‖_F suffices (with a factor 10 of margin for round-off).
bool certifiedPositiveDefinite(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::MatrixXd& H, double tol) {
  if (llt.info() != Eigen::Success) return false;
  const double trace_inv = traceOfInverse(llt.matrixLLT());
  return std::isfinite(trace_inv) && trace_inv > 0.0 && 1.0 / trace_inv > 10.0 * tol * H.norm();
}
}  // namespace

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

  // T = H_MM⁺ [H_MS g_M], H_MM⁺ inverting only the informative directions of H_MM (eigenvalues
  // above eigenvalue_tolerance · λ_max). When H_MM is certified to have none below
  // (certifiedPositiveDefinite), H_MM⁺ = H_MM⁻¹ and a Cholesky factorization gives T (≈ m³/3 +
  // m³/6 flops for LLᵀ and trace(H⁻¹) = ‖L⁻¹‖_F², against ≈ 9 m³ for the eigen-decomposition
  // and H_MM⁺); otherwise the eigen-decomposition.
  const int nm = static_cast<int>(Hmm.rows()), ns = static_cast<int>(s_cols.size());
  Eigen::MatrixXd T(nm, ns + 1);
  T.leftCols(ns) = Hms;
  T.col(ns) = gm;
  if (nm > 0) {
    const Eigen::MatrixXd Hsym = 0.5 * (Hmm + Hmm.transpose());
    const Eigen::LLT<Eigen::MatrixXd> llt(Hsym);
    if (certifiedPositiveDefinite(llt, Hsym, eigenvalue_tolerance)) {
      llt.solveInPlace(T);
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hsym);
      const double tol = eigenvalue_tolerance * std::max(eig.eigenvalues().maxCoeff(), 0.0);
      const Eigen::VectorXd inv = eig.eigenvalues().unaryExpr([&](double l) { return l > tol ? 1.0 / l : 0.0; });
      const Eigen::MatrixXd Hmm_inv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
      T = (Hmm_inv * T).eval();
    }
  }
  result.hessian = Hss;
  result.gradient = gs;
  if (nm > 0) {
    result.hessian.noalias() -= Hms.transpose() * T.leftCols(ns);
    result.gradient.noalias() -= Hms.transpose() * T.col(ns);
  }
  result.hessian = 0.5 * (result.hessian + result.hessian.transpose());

  // The prior's square root. When H_S* is certified to have no eigenvalue below the tolerance
  // (certifiedPositiveDefinite, as H_MM above), its Cholesky factor H_S* = L Lᵀ gives R = Lᵀ, r0 = L⁻¹ g_S*: the
  // same ½|r0 + R δ|² as the eigen form (RᵀR = H_S*, Rᵀr0 = g_S*) for ≈ ns³/3 flops instead of
  // ≈ 9 ns³ (with the GNSS error states ns ≈ 130: the eigen-decomposition was 40 % of a
  // marginalization). Otherwise the eigen form, dropping the uninformative directions.
  Eigen::MatrixXd R;
  Eigen::VectorXd r0;
  const Eigen::LLT<Eigen::MatrixXd> llt(result.hessian);
  if (certifiedPositiveDefinite(llt, result.hessian, eigenvalue_tolerance)) {
    R = llt.matrixU();
    r0 = llt.matrixL().solve(result.gradient);
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(result.hessian);
    const double tol = eigenvalue_tolerance * std::max(eig.eigenvalues().maxCoeff(), 0.0);
    std::vector<int> keep;
    for (int i = 0; i < eig.eigenvalues().size(); ++i)
      if (eig.eigenvalues()[i] > tol) keep.push_back(i);
    result.dropped_directions = static_cast<int>(eig.eigenvalues().size() - keep.size());
    if (keep.empty()) return result;
    R.resize(static_cast<Eigen::Index>(keep.size()), ns);
    r0.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t i = 0; i < keep.size(); ++i) {
      const double l = eig.eigenvalues()[keep[i]];
      const Eigen::VectorXd v = eig.eigenvectors().col(keep[i]);
      R.row(static_cast<Eigen::Index>(i)) = std::sqrt(l) * v.transpose();
      r0[static_cast<Eigen::Index>(i)] = v.dot(result.gradient) / std::sqrt(l);
    }
  }
  result.prior = std::make_shared<LinearPriorFactor>(kept, values, R, r0);
  return result;
}

}  // namespace imgiv
