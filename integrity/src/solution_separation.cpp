#include "imgiv/integrity/solution_separation.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>

#include "row_split.h"

namespace imgiv::integrity {
namespace {

// A row of a factor's whitened Jacobian, located: the factor and the row within it.
struct RowAt {
  int factor = -1;
  int local = 0;
};

// Rows are stored factor after factor (SparseLinearSystem::factorRowOffset ascending); a row of
// an invalid factor is a zero row of A (factor −1).
RowAt locate(const SparseLinearSystem& sys, int row) {
  const int nf = static_cast<int>(sys.factorHandles().size());
  int lo = 0, hi = nf;  // the last factor whose first row is ≤ row
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (sys.factorRowOffset(mid) <= row ? lo : hi) = mid;
  }
  for (int i = lo; i >= 0 && sys.factorRowOffset(i) == sys.factorRowOffset(lo); --i) {
    const LinearizedFactor& lin = sys.linearizedFactor(i);
    if (lin.valid && row < sys.factorRowOffset(i) + static_cast<int>(lin.b.size())) return {i, row - sys.factorRowOffset(i)};
  }
  return {};
}

// A_Fᵀ on the columns column_of maps the system's to (−1: a column left out), from the rows'
// factors only: a row read outside them is a caller's error.
Eigen::MatrixXd rowsTransposed(const SparseLinearSystem& sys, const std::vector<RowAt>& at,
                               const std::vector<int>* column_of, int columns) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(columns, static_cast<Eigen::Index>(at.size()));
  for (std::size_t j = 0; j < at.size(); ++j) {
    if (at[j].factor < 0) continue;
    const LinearizedFactor& lin = sys.linearizedFactor(at[j].factor);
    const std::span<const int> blocks = sys.factorBlocks(at[j].factor);
    for (std::size_t a = 0; a < blocks.size(); ++a) {
      const int c0 = column_of ? (*column_of)[static_cast<std::size_t>(sys.blockOffset(blocks[a]))] : sys.blockOffset(blocks[a]);
      if (c0 < 0) throw std::logic_error("subSolutions: an extra row reads a state only the common rows read");
      B.col(static_cast<Eigen::Index>(j)).segment(c0, sys.blockDim(blocks[a])) = lin.A[a].row(at[j].local).transpose();
    }
  }
  return B;
}

std::vector<RowAt> located(const SparseLinearSystem& sys, const std::vector<int>& rows) {
  std::vector<RowAt> at;
  at.reserve(rows.size());
  for (int r : rows) at.push_back(locate(sys, r));
  return at;
}

// Removing rows F from a problem whose position map, solve and residuals are given: with
// K_F = G H⁻¹ A_Fᵀ, S = S̃_FF and e_F the post-fit residuals of F, the position moves by
// −K_F S⁺ e_F and its covariance grows by K_F S⁺ K_Fᵀ (the Woodbury identity). S's eigenvalues
// lie in [0, 1]; those at round-off are the directions only F observes: harmless where K_F has
// no component, the position not observable without F otherwise.
struct Downdate {
  bool observable = false;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  Eigen::Matrix3d added = Eigen::Matrix3d::Zero();
  double chi_square_drop = 0.0;  // e_Fᵀ S⁺ e_F: what the rows' removal takes out of the RSS
  int rank = 0;                  // rank(S): the degrees of freedom the removal takes
};

// A fit's χ² over the window and its degrees of freedom (the base a removal is taken from).
struct Fit {
  double chi_square = 0.0;
  int dof = 0;
};

// Rows at the excluded factors' negligible weight carry no information and no residual: not counted.
int activeRows(const SparseLinearSystem& sys, const std::vector<char>* left_out = nullptr) {
  int n = 0;
  for (int r = 0; r < sys.rows(); ++r) {
    const std::size_t i = static_cast<std::size_t>(r);
    n += sys.rowInfo()[i].role != RowRole::kExcluded && !(left_out && (*left_out)[i]);
  }
  return n;
}

// The window's own fit: Σ e² over the rows, rows − n degrees of freedom (H has full rank: it is factorized).
Fit windowFit(const FusedAnalysis& analysis) {
  return {analysis.residuals().squaredNorm(), activeRows(analysis.system()) - analysis.system().dimension()};
}

// No rows removed.
Downdate nothingRemoved() {
  Downdate d;
  d.observable = true;
  return d;
}

Downdate downdate(const Eigen::MatrixXd& K_F, Eigen::MatrixXd S, const Eigen::VectorXd& e_F) {
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const Eigen::MatrixXd KV = K_F * eig.eigenvectors();  // 3 × |F|
  const double kv_scale = std::max(KV.norm(), 1e-300);
  Eigen::VectorXd inv(S.rows());
  Downdate d;
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    const bool null_direction = lambda(i) < 1e-9;
    if (null_direction && KV.col(i).norm() > 1e-6 * kv_scale) return d;  // G reads a state only F held
    inv(i) = null_direction ? 0.0 : 1.0 / lambda(i);
  }
  d.observable = true;
  const Eigen::VectorXd v_e = eig.eigenvectors().transpose() * e_F;
  d.shift = -KV * inv.asDiagonal() * v_e;
  d.chi_square_drop = v_e.cwiseAbs2().dot(inv);
  d.rank = static_cast<int>((inv.array() > 0.0).count());
  d.added = KV * inv.asDiagonal() * KV.transpose();
  d.added = 0.5 * (d.added + d.added.transpose()).eval();
  return d;
}

SubSolution fromDowndate(const Downdate& d, const Eigen::Vector3d& base_separation, const Eigen::Matrix3d& base_covariance,
                         const Eigen::Matrix3d& full_covariance, const Fit& base_fit) {
  SubSolution out;
  if (!d.observable) return out;
  out.position_observable = true;
  out.separation = base_separation + d.shift;
  out.covariance = base_covariance + d.added;
  out.separation_covariance = out.covariance - full_covariance;
  out.chi_square = std::max(0.0, base_fit.chi_square - d.chi_square_drop);
  out.dof = base_fit.dof - d.rank;
  return out;
}

// S positive definite and well conditioned (no eigenvalue near the round-off that marks a null
// direction, S's eigenvalues lie in [0, 1]): the same downdate from S's Cholesky factor, a third
// of the eigendecomposition's cost — what the satellite pairs need. Empty when S is not.
std::optional<Downdate> fullRankDowndate(const Eigen::MatrixXd& K_F, const Eigen::MatrixXd& S, const Eigen::VectorXd& e_F) {
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success || llt.rcond() < 1e-6 || llt.matrixLLT().diagonal().minCoeff() < 1e-3) return std::nullopt;
  Downdate d;
  d.observable = true;
  const Eigen::VectorXd s_e = llt.solve(e_F);
  d.shift = -K_F * s_e;
  d.chi_square_drop = e_F.dot(s_e);
  d.rank = static_cast<int>(S.rows());
  const Eigen::MatrixXd l_k = llt.matrixL().solve(K_F.transpose());  // L⁻¹ K_Fᵀ
  d.added = l_k.transpose() * l_k;
  return d;
}

// One row set's part of the Woodbury identity on the window's factorization: A_Fᵀ (dense, and
// sparse for the cross terms with other sets), X = H⁻¹ A_Fᵀ, K_F (K's columns), e_F and
// S̃_FF = I − A_F X.
struct WoodburyRows {
  Eigen::MatrixXd X, K, S;
  Eigen::SparseMatrix<double> At;
  Eigen::VectorXd e;
};

WoodburyRows woodburyRows(const FusedAnalysis& analysis, const std::vector<int>& rows) {
  const SparseLinearSystem& sys = analysis.system();
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  const Eigen::MatrixXd At = rowsTransposed(sys, located(sys, rows), nullptr, sys.dimension());
  WoodburyRows w;
  w.X = analysis.marginals().solve(At);  // |F| right-hand sides of one factorization
  w.K.resize(3, m);
  w.e.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    w.K.col(j) = analysis.hatRows().col(rows[static_cast<std::size_t>(j)]);
    w.e(j) = analysis.residuals()(rows[static_cast<std::size_t>(j)]);
  }
  w.S = Eigen::MatrixXd::Identity(m, m) - At.transpose() * w.X;
  w.At = At.sparseView();
  return w;
}

// fit: the window's own (windowFit), computed once for all the sets removed from it.
SubSolution woodburySub(const FusedAnalysis& analysis, const Fit& fit, const Eigen::MatrixXd& K_F,
                        const Eigen::MatrixXd& S, const Eigen::VectorXd& e_F) {
  const Eigen::Matrix3d& P = analysis.positionCovariance();
  const std::optional<Downdate> fast = fullRankDowndate(K_F, S, e_F);
  return fromDowndate(fast ? *fast : downdate(K_F, S, e_F), Eigen::Vector3d::Zero(), P, P, fit);
}

SubSolution byWoodbury(const FusedAnalysis& analysis, const std::vector<int>& removed_rows) {
  const WoodburyRows w = woodburyRows(analysis, removed_rows);
  return woodburySub(analysis, windowFit(analysis), w.K, w.S, w.e);
}

// Without the rows of a and b together: S̃ of the union from the two sets' own S̃ and their cross
// term A_a H⁻¹ A_bᵀ = A_a X_b, no further solve.
SubSolution pairByWoodbury(const FusedAnalysis& analysis, const Fit& fit, const WoodburyRows& a, const WoodburyRows& b) {
  const Eigen::Index ma = a.S.rows(), mb = b.S.rows();
  Eigen::MatrixXd S(ma + mb, ma + mb);
  S.topLeftCorner(ma, ma) = a.S;
  S.bottomRightCorner(mb, mb) = b.S;
  S.topRightCorner(ma, mb) = -(a.At.transpose() * b.X);
  S.bottomLeftCorner(mb, ma) = S.topRightCorner(ma, mb).transpose();
  Eigen::MatrixXd K(3, ma + mb);
  K << a.K, b.K;
  Eigen::VectorXd e(ma + mb);
  e << a.e, b.e;
  return woodburySub(analysis, fit, K, S, e);
}

// The window without the common rows C, from a factorization of the other rows' information
// H_O on the columns they read (ε-regularized, refined against H_O itself): its position
// x̂_O = H_O⁻¹ A_Oᵀ b_O (A_Oᵀ b_O = Aᵀ b − A_Cᵀ b_C there) against the full one's G δ = K b, its
// covariance gᵀ H_O⁻¹ g; then each extra set of rows by a downdate of it.
class ReducedProblem {
 public:
  ReducedProblem(const FusedAnalysis& analysis, const std::vector<int>& common_rows)
      : analysis_(analysis), sys_(analysis.system()), split_(detail::splitOf(analysis.marginals(), common_rows)) {
    g_ = Eigen::MatrixXd::Zero(split_.o_columns, 3);  // Gᵀ on O's columns
    const Eigen::MatrixXd& G = analysis.positionMap();
    for (int c = 0; c < sys_.dimension(); ++c) {
      if (G.col(c).isZero()) continue;
      const int oc = split_.column[static_cast<std::size_t>(c)];
      if (oc < 0) return;  // G reads a state only the removed rows held
      g_.row(oc) = G.col(c).transpose();
    }
    h_ = detail::othersInformation(sys_, split_, &eps_);
    ho_.compute(h_);
    if (ho_.info() != Eigen::Success) return;
    Eigen::MatrixXd step;
    W_ = solve(g_, &step);
    P_ = g_.transpose() * W_;
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    for (int q = 0; q < 3; ++q)
      if (std::abs(g_.col(q).dot(step.col(q))) > 1e-3 * P_(q, q)) return;  // still > 0.1 % after the refinements
    b_ = sys_.whitenedErrors();
    const Eigen::VectorXd Atb = sys_.applyJacobianTranspose(b_);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(split_.o_columns);
    for (int c = 0; c < sys_.dimension(); ++c)
      if (const int oc = split_.column[static_cast<std::size_t>(c)]; oc >= 0) rhs(oc) = Atb(c);
    detail::forEachEntryOfT(sys_, split_, common_rows, [&](Eigen::Index t, int c, double v) {
      rhs(c) -= v * b_(common_rows[static_cast<std::size_t>(t)]);
    });
    delta_ = solve(rhs);
    separation_ = g_.transpose() * delta_ - analysis.positionChange(b_);
    // RSS_O = b_Oᵀb_O − rhsᵀ H_O⁻¹ rhs over the rows of O; H_O has full rank on its columns.
    double b_o = 0.0;
    for (int r = 0; r < sys_.rows(); ++r)
      if (!split_.in_t[static_cast<std::size_t>(r)]) b_o += b_(r) * b_(r);
    fit_ = {std::max(0.0, b_o - rhs.dot(delta_)), activeRows(sys_, &split_.in_t) - split_.o_columns};
    observable_ = true;
  }

  /// The sub-solution without the common rows and extra (rows of O).
  SubSolution without(const std::vector<int>& extra) const {
    const Eigen::Matrix3d& P_full = analysis_.positionCovariance();
    if (!observable_) return {};
    if (extra.empty()) return fromDowndate(nothingRemoved(), separation_, P_, P_full, fit_);
    for (int r : extra)
      if (split_.in_t[static_cast<std::size_t>(r)])
        throw std::invalid_argument("subSolutions: row " + std::to_string(r) + " is among the common rows");
    const Eigen::Index m = static_cast<Eigen::Index>(extra.size());
    const Eigen::MatrixXd At = rowsTransposed(sys_, located(sys_, extra), &split_.column, split_.o_columns);
    // S̃ of the extra rows in the reduced problem, from an unrefined solve (the ε's share is
    // 1e-12 of H_O's diagonal); K_F = gᵀ H_O⁻¹ A_Fᵀ from the refined W = H_O⁻¹ g.
    const Eigen::MatrixXd X = ho_.solve(At);
    Eigen::VectorXd e(m);  // the reduced problem's post-fit residuals of the extra rows
    const Eigen::VectorXd a_delta = At.transpose() * delta_;
    for (Eigen::Index j = 0; j < m; ++j) e(j) = b_(extra[static_cast<std::size_t>(j)]) - a_delta(j);
    const Downdate d = downdate(W_.transpose() * At, Eigen::MatrixXd::Identity(m, m) - At.transpose() * X, e);
    return fromDowndate(d, separation_, P_, P_full, fit_);
  }

 private:
  // H_O⁻¹ y by the ε-regularized factorization and kRefinements steps of refinement against
  // H_O itself; each step shrinks the ε's part by its share, so a share that stays is a direction
  // no row of O observes. step: the last step.
  static constexpr int kRefinements = 4;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& y, Eigen::MatrixXd* step = nullptr) const {
    Eigen::MatrixXd x = ho_.solve(y);
    for (int i = 0; i < kRefinements; ++i) {
      const Eigen::MatrixXd h_x = h_.selfadjointView<Eigen::Lower>() * x - eps_.asDiagonal() * x;
      const Eigen::MatrixXd d = ho_.solve(y - h_x);
      x += d;
      if (step && i + 1 == kRefinements) *step = d;
    }
    return x;
  }

  const FusedAnalysis& analysis_;
  const SparseLinearSystem& sys_;
  detail::RowSplit split_;
  Eigen::MatrixXd g_, W_;
  Eigen::SparseMatrix<double> h_;
  Eigen::VectorXd eps_, b_, delta_;
  detail::OthersFactorization ho_;
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d separation_ = Eigen::Vector3d::Zero();
  Fit fit_;
  bool observable_ = false;
};

void checkRows(const SparseLinearSystem& sys, const std::vector<int>& rows) {
  for (int r : rows)
    if (r < 0 || r >= sys.rows())
      throw std::out_of_range("subSolution: row " + std::to_string(r) + " of " + std::to_string(sys.rows()));
}

}  // namespace

SubSolution subSolution(const FusedAnalysis& analysis, const std::vector<int>& removed_rows,
                        SubSolutionMethod method) {
  checkRows(analysis.system(), removed_rows);
  if (removed_rows.empty()) return fromDowndate(nothingRemoved(), Eigen::Vector3d::Zero(), analysis.positionCovariance(),
                                                analysis.positionCovariance(), windowFit(analysis));
  if (method == SubSolutionMethod::kAuto)
    method = removed_rows.size() <= 256 ? SubSolutionMethod::kWoodbury : SubSolutionMethod::kRefactorize;
  return method == SubSolutionMethod::kWoodbury ? byWoodbury(analysis, removed_rows)
                                                : ReducedProblem(analysis, removed_rows).without({});
}

std::vector<SubSolution> subSolutions(const FusedAnalysis& analysis, const std::vector<int>& common_rows,
                                      const std::vector<std::vector<int>>& extra_rows) {
  checkRows(analysis.system(), common_rows);
  for (const auto& e : extra_rows) checkRows(analysis.system(), e);
  std::vector<SubSolution> out;
  out.reserve(extra_rows.size());
  if (common_rows.empty()) {
    for (const auto& e : extra_rows) out.push_back(subSolution(analysis, e));
    return out;
  }
  const ReducedProblem reduced(analysis, common_rows);
  for (const auto& e : extra_rows) out.push_back(reduced.without(e));
  return out;
}

GroupSubSolutions groupSubSolutions(const FusedAnalysis& analysis, const std::vector<std::vector<int>>& groups,
                                    bool with_pairs) {
  std::vector<WoodburyRows> parts;
  parts.reserve(groups.size());
  GroupSubSolutions out;
  const Fit fit = windowFit(analysis);
  for (const auto& g : groups) {
    checkRows(analysis.system(), g);
    if (g.empty()) throw std::invalid_argument("groupSubSolutions: an empty group");
    parts.push_back(woodburyRows(analysis, g));
    out.single.push_back(woodburySub(analysis, fit, parts.back().K, parts.back().S, parts.back().e));
  }
  if (!with_pairs) return out;
  out.pairs.reserve(parts.size() * (parts.size() - 1) / 2);
  for (std::size_t a = 0; a < parts.size(); ++a)
    for (std::size_t b = a + 1; b < parts.size(); ++b) out.pairs.push_back(pairByWoodbury(analysis, fit, parts[a], parts[b]));
  return out;
}

}  // namespace imgiv::integrity
