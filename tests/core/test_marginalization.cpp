// Schur-complement marginalization against dense algebra, and its exactness on a linear
// problem: the remaining variables' solution is the same with the prior as with the full graph.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "factor_testing.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/core/sparse_linear_system.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {
Eigen::VectorXd solveFull(const FactorGraph& graph, const Values& values, const std::vector<Key>& keys) {
  SparseLinearSystem system(graph, values);
  system.linearize(values);
  CholmodFactorization chol;
  chol.analyze(system);
  chol.factorize(system);
  const Eigen::VectorXd x = chol.solve(Eigen::VectorXd(-system.gradient()));
  std::vector<double> out;
  for (Key k : keys) {
    const int b = system.blockIndex(k);
    for (int d = 0; d < system.blockDim(b); ++d) out.push_back(x[system.blockOffset(b) + d]);
  }
  return Eigen::Map<Eigen::VectorXd>(out.data(), out.size());
}
}  // namespace

TEST(Marginalization, PriorEqualsTheDenseSchurComplement) {
  RandomProblem p = makeVioShapedProblem(12, 40, 11);
  const std::vector<Key> marg{p.states[0], p.states[1]};
  const std::vector<FactorHandle> handles = factorsTouching(p.graph, marg);
  const MarginalizationResult result = marginalize(p.graph, p.values, handles, marg);
  ASSERT_TRUE(result.prior);

  // Dense: stack the touching factors' whitened rows, order columns [M, S].
  SparseLinearSystem sub(p.graph, p.values, handles);
  sub.linearize(p.values);
  const Eigen::MatrixXd A = sub.denseJacobian();
  const Eigen::VectorXd b = sub.whitenedErrors();
  std::vector<int> m_cols, s_cols;
  for (int blk = 0; blk < sub.numBlocks(); ++blk) {
    const bool is_m = std::find(marg.begin(), marg.end(), sub.keys()[blk]) != marg.end();
    for (int d = 0; d < sub.blockDim(blk); ++d) (is_m ? m_cols : s_cols).push_back(sub.blockOffset(blk) + d);
  }
  auto cols = [&](const std::vector<int>& c) {
    Eigen::MatrixXd out(A.rows(), c.size());
    for (std::size_t j = 0; j < c.size(); ++j) out.col(j) = A.col(c[j]);
    return out;
  };
  const Eigen::MatrixXd Am = cols(m_cols), As = cols(s_cols);
  const Eigen::MatrixXd Hmm = Am.transpose() * Am;
  const Eigen::MatrixXd Hsm = As.transpose() * Am;
  const Eigen::MatrixXd Hs = As.transpose() * As - Hsm * Hmm.inverse() * Hsm.transpose();
  const Eigen::VectorXd gs = As.transpose() * b - Hsm * Hmm.inverse() * (Am.transpose() * b);
  EXPECT_LT((result.hessian - Hs).norm(), 1e-9 * Hs.norm());
  EXPECT_LT((result.gradient - gs).norm(), 1e-9 * std::max(1.0, gs.norm()));
  // The prior factor carries exactly that information: RᵀR = H_S*, Rᵀ r0 = g_S*.
  const LinearPriorFactor& prior = *result.prior;
  EXPECT_LT((prior.R().transpose() * prior.R() - Hs).norm(), 1e-8 * Hs.norm());
  EXPECT_LT((prior.R().transpose() * prior.r0() - gs).norm(), 1e-8 * std::max(1.0, gs.norm()));
  EXPECT_CORRECT_FACTOR_JACOBIANS(prior, p.values, 1e-6);
}

TEST(Marginalization, IsExactOnALinearProblem) {
  RandomProblem p = makeVioShapedProblem(12, 40, 12);
  const std::vector<Key> marg{p.states[0]};
  const std::vector<FactorHandle> handles = factorsTouching(p.graph, marg);
  const MarginalizationResult result = marginalize(p.graph, p.values, handles, marg);
  ASSERT_TRUE(result.prior);

  std::vector<Key> remaining;
  for (Key k : p.values.keys())
    if (k != p.states[0]) remaining.push_back(k);
  const Eigen::VectorXd full = solveFull(p.graph, p.values, remaining);

  FactorGraph reduced = p.graph;
  for (FactorHandle h : handles) reduced.remove(h);
  reduced.add(result.prior);
  Values reduced_values = p.values;
  reduced_values.erase(p.states[0]);
  const Eigen::VectorXd with_prior = solveFull(reduced, reduced_values, remaining);
  EXPECT_LT((with_prior - full).norm(), 1e-9 * full.norm());
}
