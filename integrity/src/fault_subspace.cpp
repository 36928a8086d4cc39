#include "imgiv/integrity/fault_subspace.h"

#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Eigenvalues>

namespace imgiv::integrity {

FaultDirection combineFaults(const std::vector<FaultDirection>& basis, const Eigen::VectorXd& c) {
  std::map<int, double> v;
  for (std::size_t j = 0; j < basis.size(); ++j)
    for (std::size_t i = 0; i < basis[j].rows.size(); ++i)
      v[basis[j].rows[i]] += c[static_cast<Eigen::Index>(j)] * basis[j].values[static_cast<Eigen::Index>(i)];
  FaultDirection out;
  out.values.resize(static_cast<Eigen::Index>(v.size()));
  Eigen::Index k = 0;
  for (const auto& [row, x] : v) {
    out.rows.push_back(row);
    out.values[k++] = x;
  }
  return out;
}

int worseHorizontalAxis(const SubspaceSlope& s, double above) {
  int axis = -1;
  for (int q = 0; q < 2; ++q) {
    if (!std::isfinite(s.slope[q]) || !(s.slope[q] > above) || !(s.argmax[static_cast<std::size_t>(q)].norm() > 0.0)) continue;
    axis = q;
    above = s.slope[q];
  }
  return axis;
}

FaultDirection sumOfFaults(const FaultDirection& a, const FaultDirection& b) {
  return combineFaults({a, b}, Eigen::Vector2d::Ones());
}

namespace {
// D of more directions than one chunk of solves holds: d of the basis and of the pairwise sums
// (one faultEffects call), D_ab = (d_{a+b} − d_a − d_b) / 2.
void noncentralityFromPairs(const FusedAnalysis& analysis, const std::vector<FaultDirection>& basis,
                            const std::vector<int>& test_rows, SubspaceSlope& out) {
  const int p = static_cast<int>(basis.size());
  std::vector<FaultDirection> faults = basis;
  for (int a = 0; a < p; ++a)
    for (int b = a + 1; b < p; ++b) faults.push_back(sumOfFaults(basis[static_cast<std::size_t>(a)], basis[static_cast<std::size_t>(b)]));
  const std::vector<FaultEffect> eff = analysis.faultEffects(faults, {test_rows});
  for (int a = 0; a < p; ++a) {
    out.noncentrality(a, a) = eff[static_cast<std::size_t>(a)].noncentrality[0];
    out.effects.col(a) = eff[static_cast<std::size_t>(a)].position_effect;
  }
  std::size_t k = static_cast<std::size_t>(p);
  for (int a = 0; a < p; ++a)
    for (int b = a + 1; b < p; ++b, ++k)
      out.noncentrality(a, b) = out.noncentrality(b, a) =
          0.5 * (eff[k].noncentrality[0] - out.noncentrality(a, a) - out.noncentrality(b, b));
}

// D and K U of the basis against the test: one chunk of solves, or the pairwise sums.
void basisGram(const FusedAnalysis& analysis, const std::vector<FaultDirection>& basis, const std::vector<int>& test_rows,
               SubspaceSlope& out) {
  const int p = static_cast<int>(basis.size());
  out.noncentrality = Eigen::MatrixXd::Zero(p, p);
  out.effects = Eigen::MatrixXd::Zero(3, p);
  if (p == 0) return;
  if (basis.size() <= FusedAnalysis::kGramFaults) {
    // D from the test residuals of the basis directions: one chunk of solves.
    FaultGram gram = analysis.faultGram(basis, test_rows);
    out.noncentrality = std::move(gram.noncentrality);
    out.effects = std::move(gram.effects);
  } else {
    noncentralityFromPairs(analysis, basis, test_rows, out);
  }
}

// R = UᵀU of the basis over the union of its rows.
Eigen::MatrixXd basisMetric(const std::vector<FaultDirection>& basis) {
  const int p = static_cast<int>(basis.size());
  const FaultDirection all = combineFaults(basis, Eigen::VectorXd::Zero(p));  // the union of the rows
  std::map<int, Eigen::Index> index;
  for (std::size_t i = 0; i < all.rows.size(); ++i) index[all.rows[i]] = static_cast<Eigen::Index>(i);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(all.rows.size()), p);
  for (int j = 0; j < p; ++j)
    for (std::size_t i = 0; i < basis[static_cast<std::size_t>(j)].rows.size(); ++i)
      dense(index[basis[static_cast<std::size_t>(j)].rows[i]], j) += basis[static_cast<std::size_t>(j)].values[static_cast<Eigen::Index>(i)];
  return dense.transpose() * dense;
}

// The slope and argmax per axis of the span with Gram D (out.noncentrality), effects K U
// (out.effects) and metric R, in the coordinates c of the basis.
void slopeOfSpan(const Eigen::MatrixXd& R, const Eigen::Vector3d& xi, SubspaceSlope& out) {
  const Eigen::Index p = R.rows();
  for (auto& a : out.argmax) a = Eigen::VectorXd::Zero(p);
  if (p == 0) return;
  // An R-orthonormal basis T of the span (dependent directions dropped).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> re(R);
  const double rmax = re.eigenvalues().maxCoeff();
  if (!(rmax > 0.0)) return;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < p; ++j)
    if (re.eigenvalues()[j] > 1e-12 * rmax) keep.push_back(j);
  Eigen::MatrixXd T(p, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j)
    T.col(static_cast<Eigen::Index>(j)) = re.eigenvectors().col(keep[j]) / std::sqrt(re.eigenvalues()[keep[j]]);
  // In the R-orthonormal coordinates a: c = T a, ‖U c‖ = ‖a‖, d = aᵀ (Tᵀ D T) a ∈ [0, ‖a‖²].
  const Eigen::MatrixXd Dt = T.transpose() * out.noncentrality * T;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> de(0.5 * (Dt + Dt.transpose()));
  const Eigen::MatrixXd W = T * de.eigenvectors();  // c-coordinates of the eigen-directions, ‖U w_j‖ = 1
  const Eigen::VectorXd& m = de.eigenvalues();
  for (int q = 0; q < 3; ++q) {
    const Eigen::VectorXd g = W.transpose() * out.effects.row(q).transpose();  // k_qᵀ w_j
    double s2 = 0.0;
    bool infinite = false;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(p);
    for (Eigen::Index j = 0; j < m.size(); ++j) {
      if (m[j] <= 1e-12) {
        if (std::abs(g[j]) > 1e-8 * xi[q]) infinite = true;  // ‖U w_j‖ = 1: movesPosition's rule
        continue;
      }
      s2 += g[j] * g[j] / m[j];
      c += W.col(j) * (g[j] / m[j]);
    }
    if (infinite) {
      out.slope[q] = std::numeric_limits<double>::infinity();
      continue;
    }
    out.slope[q] = std::sqrt(s2);
    if (s2 > 0.0) out.argmax[static_cast<std::size_t>(q)] = c;
  }
}
}  // namespace

SubspaceSlope subspaceSlope(const FusedAnalysis& analysis, const std::vector<FaultDirection>& basis,
                            const std::vector<int>& test_rows) {
  SubspaceSlope out;
  basisGram(analysis, basis, test_rows, out);
  slopeOfSpan(basisMetric(basis), analysis.positionSigma(), out);
  return out;
}

std::vector<SubspaceSlope> memberSubspaceSlopes(const FusedAnalysis& analysis, const SubspaceUnion& subspaces,
                                                const std::vector<int>& test_rows) {
  SubspaceSlope whole;
  basisGram(analysis, subspaces.basis, test_rows, whole);
  const Eigen::MatrixXd R = basisMetric(subspaces.basis);
  const Eigen::Vector3d xi = analysis.positionSigma();
  std::vector<SubspaceSlope> out;
  for (const Eigen::MatrixXd& M : subspaces.members) {
    SubspaceSlope s;  // U_a = U M: D_a = Mᵀ D M, K U_a = (K U) M, R_a = Mᵀ R M
    s.noncentrality = M.transpose() * whole.noncentrality * M;
    s.effects = whole.effects * M;
    slopeOfSpan(M.transpose() * R * M, xi, s);
    out.push_back(std::move(s));
  }
  return out;
}

Eigen::Vector3d worstPairSlope(const FusedAnalysis& analysis, const std::vector<FaultDirection>& faults,
                               const std::vector<int>& test_rows) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  const Eigen::Index n = static_cast<Eigen::Index>(faults.size());
  if (n < 2) return out;
  const SubspaceSlope all = subspaceSlope(analysis, faults, test_rows);
  Eigen::VectorXd scale(n);  // 1 / ‖u_a‖
  for (Eigen::Index a = 0; a < n; ++a) {
    const double norm = faults[static_cast<std::size_t>(a)].values.norm();
    scale[a] = norm > 0.0 ? 1.0 / norm : 0.0;
  }
  const Eigen::Vector3d xi = analysis.positionSigma();
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = a + 1; b < n; ++b) {
      Eigen::Matrix2d D;
      D << all.noncentrality(a, a) * scale[a] * scale[a], all.noncentrality(a, b) * scale[a] * scale[b],
          all.noncentrality(b, a) * scale[b] * scale[a], all.noncentrality(b, b) * scale[b] * scale[b];
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(D);
      for (int q = 0; q < 3; ++q) {
        const Eigen::Vector2d k(all.effects(q, a) * scale[a], all.effects(q, b) * scale[b]);
        const Eigen::Vector2d g = es.eigenvectors().transpose() * k;
        double s2 = 0.0;
        for (int j = 0; j < 2; ++j) {
          if (es.eigenvalues()[j] <= 1e-12) {
            if (std::abs(g[j]) > 1e-8 * xi[q]) s2 = std::numeric_limits<double>::infinity();
            continue;
          }
          s2 += g[j] * g[j] / es.eigenvalues()[j];
        }
        out[q] = std::max(out[q], std::sqrt(s2));
      }
    }
  return out;
}

}  // namespace imgiv::integrity
