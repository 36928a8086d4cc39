#include "imgiv/integrity/row_group_subspace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "imgiv/integrity/all_rows_subspace.h"
#include "imgiv/integrity/fault_subspace.h"

namespace imgiv::integrity {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// √(k_qᵀ B⁺ k_q) per axis from the eigenpairs of B (unit directions on the group's rows: ‖u‖ = 1,
// so a direction with eigenvalue ≤ 1e-12 that moves axis q by more than 1e-8 ξ_q is ∞, as in
// subspaceSlope).
Eigen::Vector3d boundFromGram(const Eigen::MatrixXd& B, const Eigen::MatrixXd& k, const Eigen::Vector3d& xi) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(B);
  const Eigen::MatrixXd g = k * es.eigenvectors();  // 3 × p: k_qᵀ w_j
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int q = 0; q < 3; ++q) {
    double s2 = 0.0;
    for (Eigen::Index j = 0; j < B.rows(); ++j) {
      const double m = es.eigenvalues()[j];
      if (m <= 1e-12) {
        if (std::abs(g(q, j)) > 1e-8 * xi[q]) s2 = kInf;
        continue;
      }
      s2 += g(q, j) * g(q, j) / m;
    }
    out[q] = std::sqrt(s2);
  }
  return out;
}

std::vector<FaultDirection> unitRows(const std::vector<int>& group) {
  std::vector<FaultDirection> basis;
  for (int r : group) basis.push_back(unitRowFault(r));
  return basis;
}
// The group's horizontal worst into worst when its slope is the largest so far: over unit rows
// (independent, R = I) the coefficients are u's values on the rows.
void keepWorstGroup(const SubspaceSlope& s, int index, const std::vector<int>& group, WorstGroupFault& worst) {
  const int q = worseHorizontalAxis(s, worst.slope);
  if (q >= 0) worst = {index, q, s.slope[q], {group, s.argmax[static_cast<std::size_t>(q)].normalized()}};
}
}  // namespace

Eigen::Vector3d rowGroupSlopeBound(const FusedAnalysis& analysis, const std::vector<int>& group,
                                   const std::vector<int>& sorted_test_rows) {
  std::vector<int> read;  // J': the rows of J whose S̃ row the selected inverse holds
  const Eigen::MatrixXd S_read = analysis.groupResiduals(group, &read);
  // Only J' ∩ T enters the test: B_J over those rows stays ≼ D_J when J reaches outside T.
  Eigen::MatrixXd S(0, S_read.cols());  // S̃_(J'∩T)J
  for (std::size_t i = 0; i < read.size(); ++i)
    if (std::binary_search(sorted_test_rows.begin(), sorted_test_rows.end(), read[i])) {
      S.conservativeResize(S.rows() + 1, Eigen::NoChange);
      S.row(S.rows() - 1) = S_read.row(static_cast<Eigen::Index>(i));
    }
  Eigen::MatrixXd k(3, static_cast<Eigen::Index>(group.size()));
  for (std::size_t j = 0; j < group.size(); ++j) k.col(static_cast<Eigen::Index>(j)) = analysis.hatRows().col(group[j]);
  return boundFromGram(S.transpose() * S, k, analysis.positionSigma());
}

RowGroupSlope rowGroupSlope(const FusedAnalysis& analysis, const std::vector<std::vector<int>>& groups,
                            const std::vector<int>& test_rows, int exact_limit) {
  RowGroupSlope out;
  const Eigen::Vector3d xi = analysis.positionSigma();
  std::vector<Eigen::Vector3d> bound(groups.size(), Eigen::Vector3d::Zero());
  std::vector<std::size_t> small;
  std::vector<int> sorted_test = test_rows;
  std::sort(sorted_test.begin(), sorted_test.end());
  auto inTest = [&](int r) { return std::binary_search(sorted_test.begin(), sorted_test.end(), r); };
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty()) continue;
    // A group reaching outside the test (a satellite's older rows) is solved exactly whatever its
    // size: a test over the group alone would test rows that the block's test does not.
    const bool inside = std::all_of(groups[g].begin(), groups[g].end(), inTest);
    if (static_cast<int>(groups[g].size()) > exact_limit && inside) {
      out.slope = out.slope.cwiseMax(allRowsSlope(analysis, groups[g]).slope);
      ++out.large_groups;
      continue;
    }
    bound[g] = rowGroupSlopeBound(analysis, groups[g], sorted_test);
    small.push_back(g);
  }
  // Largest bound (relative to ξ) first, so that the running max rises early and prunes the rest.
  auto key = [&](std::size_t g) { return bound[g].cwiseQuotient(xi.cwiseMax(1e-300)).maxCoeff(); };
  std::sort(small.begin(), small.end(), [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
  for (std::size_t g : small) {
    if (!(bound[g].array() > out.slope.array()).any()) {
      ++out.bounded;
      continue;
    }
    const SubspaceSlope exact = subspaceSlope(analysis, unitRows(groups[g]), test_rows);
    out.slope = out.slope.cwiseMax(exact.slope);
    keepWorstGroup(exact, static_cast<int>(g), groups[g], out.worst);
    ++out.exact;
  }
  return out;
}

}  // namespace imgiv::integrity
