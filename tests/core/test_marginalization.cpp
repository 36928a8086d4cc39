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

// H_MM without information in some directions (a marginalized landmark seen only along one
// line of its 3 coordinates): the Cholesky shortcut's certificate fails and the eigen path
// inverts only the informative directions, H_S* = H_SS − H_SM H_MM⁺ H_MS against the dense
// pseudo-inverse; with a well-conditioned H_MM, the same formula with the inverse (the
// Cholesky path) in the test above.
TEST(Marginalization, RankDeficientMarginalBlockUsesThePseudoInverse) {
  RandomProblem p = makeVioShapedProblem(12, 40, 13);
  const Key lm = Symbol('z', 0);
  insertZeroVector(p.values, lm, 3);
  Eigen::MatrixXd Jl = Eigen::MatrixXd::Zero(2, 3);
  Jl.col(0) << 1.0, 0.5;  // only the first coordinate of z0 is observed
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd Js = Eigen::MatrixXd::Random(2, p.values.dim(p.states[3 + i]));
    p.graph.emplace<LinearFactor>(std::vector<Key>{p.states[3 + i], lm}, std::vector<Eigen::MatrixXd>{Js, Jl},
                                  Eigen::VectorXd::Random(2), NoiseModel::Isotropic(2, 1.0), SensorBlock::kVision, 0);
  }
  const std::vector<Key> marg{lm};
  const std::vector<FactorHandle> handles = factorsTouching(p.graph, marg);
  const MarginalizationResult result = marginalize(p.graph, p.values, handles, marg);
  SparseLinearSystem sub(p.graph, p.values, handles);
  sub.linearize(p.values);
  const Eigen::MatrixXd H = sub.denseHessian();
  const Eigen::VectorXd g = sub.gradient();
  std::vector<int> m_cols, s_cols;
  for (int blk = 0; blk < sub.numBlocks(); ++blk)
    for (int d = 0; d < sub.blockDim(blk); ++d) (sub.keys()[blk] == lm ? m_cols : s_cols).push_back(sub.blockOffset(blk) + d);
  auto part = [&](const std::vector<int>& r, const std::vector<int>& c) {
    Eigen::MatrixXd out(r.size(), c.size());
    for (std::size_t i = 0; i < r.size(); ++i)
      for (std::size_t j = 0; j < c.size(); ++j) out(i, j) = H(r[i], c[j]);
    return out;
  };
  const Eigen::MatrixXd Hmm = part(m_cols, m_cols), Hsm = part(s_cols, m_cols), Hss = part(s_cols, s_cols);
  Eigen::VectorXd gm(m_cols.size()), gs(s_cols.size());
  for (std::size_t i = 0; i < m_cols.size(); ++i) gm[i] = g[m_cols[i]];
  for (std::size_t i = 0; i < s_cols.size(); ++i) gs[i] = g[s_cols[i]];
  // The dense pseudo-inverse: H_MM = λ v vᵀ with v ∝ e_0 (rank 1).
  ASSERT_LT(Hmm.bottomRightCorner(2, 2).norm(), 1e-15);
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(3, 3);
  pinv(0, 0) = 1.0 / Hmm(0, 0);
  const Eigen::MatrixXd Hs = Hss - Hsm * pinv * Hsm.transpose();
  const Eigen::VectorXd gss = gs - Hsm * pinv * gm;
  EXPECT_LT((result.hessian - Hs).norm(), 1e-9 * Hs.norm());
  EXPECT_LT((result.gradient - gss).norm(), 1e-9 * std::max(1.0, gss.norm()));
}

// A separator direction without information: w is seen only along its first coordinate, so
// H_S* has rank 1 and the Cholesky square root's certificate fails; the eigen form drops the
// two empty directions and still carries H_S*, g_S* (against the dense Schur complement).
// With full information (the tests above) the prior is the Cholesky factor: square, upper
// triangular, nothing dropped.
TEST(Marginalization, UninformativeSeparatorDirectionsAreDropped) {
  FactorGraph graph;
  Values values;
  const Key x = Symbol('x', 0), w = Symbol('w', 0);
  insertZeroVector(values, x, 3);
  insertZeroVector(values, w, 3);
  Eigen::MatrixXd Jw = Eigen::MatrixXd::Zero(2, 3);
  Jw.col(0) << 1.0, 0.5;
  graph.emplace<LinearFactor>(std::vector<Key>{x}, std::vector<Eigen::MatrixXd>{Eigen::Matrix3d::Identity() * 2.0},
                              Eigen::Vector3d(0.1, -0.2, 0.3), NoiseModel::Isotropic(3, 1.0));
  graph.emplace<LinearFactor>(std::vector<Key>{x, w},
                              std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Random(2, 3), Jw},
                              Eigen::Vector2d(0.4, -0.1), NoiseModel::Isotropic(2, 0.5));
  const std::vector<FactorHandle> handles = factorsTouching(graph, {x});
  const MarginalizationResult result = marginalize(graph, values, handles, {x});
  ASSERT_TRUE(result.prior);
  EXPECT_EQ(result.dropped_directions, 2);
  EXPECT_EQ(result.prior->R().rows(), 1);

  SparseLinearSystem sub(graph, values, handles);
  sub.linearize(values);
  const Eigen::MatrixXd H = sub.denseHessian();
  const Eigen::VectorXd g = sub.gradient();
  const int ox = sub.blockOffset(sub.blockIndex(x)), ow = sub.blockOffset(sub.blockIndex(w));
  const Eigen::Matrix3d Hxx = H.block<3, 3>(ox, ox), Hwx = H.block<3, 3>(ow, ox), Hww = H.block<3, 3>(ow, ow);
  const Eigen::Matrix3d Hs = Hww - Hwx * Hxx.inverse() * Hwx.transpose();
  const Eigen::Vector3d gs = g.segment<3>(ow) - Hwx * Hxx.inverse() * g.segment<3>(ox);
  const LinearPriorFactor& prior = *result.prior;
  EXPECT_LT((prior.R().transpose() * prior.R() - Hs).norm(), 1e-10 * Hs.norm());
  EXPECT_LT((prior.R().transpose() * prior.r0() - gs).norm(), 1e-10 * std::max(1.0, gs.norm()));

  // Full information on w as well: the Cholesky form.
  graph.emplace<LinearFactor>(std::vector<Key>{w}, std::vector<Eigen::MatrixXd>{Eigen::Matrix3d::Identity()},
                              Eigen::Vector3d::Zero(), NoiseModel::Isotropic(3, 1.0));
  graph.emplace<LinearFactor>(std::vector<Key>{x, w},
                              std::vector<Eigen::MatrixXd>{Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()},
                              Eigen::Vector3d::Zero(), NoiseModel::Isotropic(3, 1.0));
  const MarginalizationResult full = marginalize(graph, values, factorsTouching(graph, {x}), {x});
  ASSERT_TRUE(full.prior);
  EXPECT_EQ(full.dropped_directions, 0);
  const Eigen::MatrixXd& R = full.prior->R();
  ASSERT_EQ(R.rows(), 3);
  EXPECT_EQ(R.cols(), 3);
  EXPECT_EQ(R.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 0.0);
  EXPECT_LT((R.transpose() * R - full.hessian).norm(), 1e-12 * full.hessian.norm());
  EXPECT_LT((R.transpose() * full.prior->r0() - full.gradient).norm(), 1e-12 * std::max(1.0, full.gradient.norm()));
}
