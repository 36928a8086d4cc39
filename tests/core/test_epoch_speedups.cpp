// The back-end shortcuts of the estimator's keyframe epoch (benchmarks/README.md) against dense
// linear algebra: the Gram-matrix assembly of large factors, the factorization that skips values it
// has already factorized, the selected inverse computed only as far as a covariance request
// needs, and Levenberg-Marquardt's undamped steps while λ is tiny.
#include <memory>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/sparse_linear_system.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

Eigen::MatrixXd randomMatrix(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = normal(rng);
  return M;
}

// The dense Jacobian's columns of the keys, in order.
std::vector<int> columnsOf(const SparseLinearSystem& s, const std::vector<Key>& keys) {
  std::vector<int> cols;
  for (Key k : keys) {
    const int b = s.blockIndex(k);
    for (int d = 0; d < s.blockDim(b); ++d) cols.push_back(s.blockOffset(b) + d);
  }
  return cols;
}

// Linearizes s at values and checks H = JᵀJ and g = Jᵀb against its dense Jacobian J (returned).
Eigen::MatrixXd expectAssemblyIsDenseAtA(SparseLinearSystem& s, const Values& values) {
  s.linearize(values);
  const Eigen::MatrixXd J = s.denseJacobian();
  const Eigen::VectorXd b = s.whitenedErrors();
  EXPECT_LT(relativeError(s.denseHessian(), J.transpose() * J), 1e-13);
  EXPECT_LT(relativeError(s.gradient(), J.transpose() * b), 1e-13);
  return J;
}

}  // namespace

TEST(EpochSpeedups, LargeFactorsAssembleAsDenseAtA) {
  // A 40-row factor on three 15-dimensional keys listed out of key order (the blocked-product
  // path of the assembly), with a chain of small factors around it.
  std::mt19937 rng(7);
  RandomProblem p = makeVioShapedProblem(12, 30, 3);
  const std::vector<Key> keys{p.states[9], p.states[2], p.states[5]};
  std::vector<Eigen::MatrixXd> A;
  for (Key k : keys) A.push_back(randomMatrix(rng, 40, p.values.dim(k)));
  p.graph.emplace<LinearFactor>(keys, A, randomMatrix(rng, 40, 1).col(0), NoiseModel::Isotropic(40, 0.7));
  SparseLinearSystem s(p.graph, p.values);
  expectAssemblyIsDenseAtA(s, p.values);
}

TEST(EpochSpeedups, PriorWithConstantGramAssemblesAsDenseAtA) {
  // A marginalization prior (LinearPriorFactor: constant R, its Gram RᵀR formed once) on three
  // keys out of key order, large enough for the blocked path; at its linearization point and
  // at moved values (b changes, RᵀR does not).
  std::mt19937 rng(11);
  RandomProblem p = makeVioShapedProblem(12, 30, 4);
  const std::vector<Key> keys{p.states[7], p.states[1], p.states[4]};
  int w = 0;
  for (Key k : keys) w += p.values.dim(k);
  const Eigen::MatrixXd R = randomMatrix(rng, w, w);
  auto prior = std::make_shared<LinearPriorFactor>(keys, p.values, R, randomMatrix(rng, w, 1).col(0));
  ASSERT_NE(prior->constantGram(), nullptr);
  p.graph.add(prior);
  SparseLinearSystem s(p.graph, p.values);
  expectAssemblyIsDenseAtA(s, p.values);
  Values moved = p.values;
  std::normal_distribution<double> normal(0.0, 0.1);
  for (Key k : keys) {
    std::vector<double> d(static_cast<std::size_t>(moved.dim(k)));
    for (double& x : d) x = normal(rng);
    moved.retractInPlace(k, d.data());
  }
  expectAssemblyIsDenseAtA(s, moved);
}

TEST(EpochSpeedups, ReusedStorageLinearizesAsAFreshSystem) {
  // The next window's system (a factor removed, one added) on the last one's Jacobian storage:
  // the same H, g and cost as a system built from scratch, bit for bit, and H = JᵀJ.
  std::mt19937 rng(13);
  RandomProblem p = makeVioShapedProblem(12, 30, 5);
  SparseLinearSystem first(p.graph, p.values);
  first.linearize(p.values);
  const std::vector<FactorHandle> handles = p.graph.handles();
  p.graph.remove(handles[3]);
  p.graph.emplace<LinearFactor>(std::vector<Key>{p.states[2], p.states[8]},
                                std::vector<Eigen::MatrixXd>{randomMatrix(rng, 3, p.values.dim(p.states[2])),
                                                             randomMatrix(rng, 3, p.values.dim(p.states[8]))},
                                randomMatrix(rng, 3, 1).col(0), NoiseModel::Isotropic(3, 0.4));
  SparseLinearSystem next(p.graph, p.values), fresh(p.graph, p.values);
  next.reuseStorageOf(first);
  expectAssemblyIsDenseAtA(next, p.values);
  fresh.linearize(p.values);
  EXPECT_EQ(next.hessianValues(), fresh.hessianValues());
  EXPECT_EQ(next.gradient(), fresh.gradient());
  EXPECT_EQ(next.cost(), fresh.cost());
}

TEST(EpochSpeedups, SmallFactorsOfOneTwoAndMoreRowsAssembleAsDenseAtA) {
  // The raw-loop assembly of small factors: 1-row factors (pseudoranges) on two and three keys
  // listed out of key order, 2-row factors (vision, in the problem), 3-row ones on one key.
  std::mt19937 rng(11);
  RandomProblem p = makeVioShapedProblem(10, 25, 5);
  for (int i = 0; i < 20; ++i) {
    const std::vector<Key> keys{p.states[(i * 3 + 4) % 10], p.landmarks[(i * 7) % 25], p.states[(i + 1) % 10]};
    std::vector<Eigen::MatrixXd> A;
    for (Key k : keys) A.push_back(randomMatrix(rng, 1, p.values.dim(k)));
    p.graph.emplace<LinearFactor>(keys, A, randomMatrix(rng, 1, 1).col(0), NoiseModel::Isotropic(1, 2.0));
    const std::vector<Key> one{p.landmarks[(i * 5) % 25]};
    p.graph.emplace<LinearFactor>(one, std::vector<Eigen::MatrixXd>{randomMatrix(rng, 3, p.values.dim(one[0]))},
                                  randomMatrix(rng, 3, 1).col(0), NoiseModel::Isotropic(3, 0.5));
  }
  SparseLinearSystem s(p.graph, p.values);
  const Eigen::MatrixXd J = expectAssemblyIsDenseAtA(s, p.values);
  // A second linearization refills the same layout (no accumulation over the first).
  s.linearize(p.values);
  EXPECT_LT(relativeError(s.denseHessian(), J.transpose() * J), 1e-13);
}

TEST(EpochSpeedups, JacobianProductsEqualTheDenseJacobians) {
  // The plain-loop products A x, Aᵀ y and A X (1-, 2- and 3-row factors, blocks of 1-6
  // columns) against the dense Jacobian.
  std::mt19937 rng(13);
  RandomProblem p = makeVioShapedProblem(10, 25, 3);
  for (int i = 0; i < 10; ++i) {
    const std::vector<Key> keys{p.states[(i * 3 + 4) % 10], p.landmarks[(i * 7) % 25]};
    std::vector<Eigen::MatrixXd> A;
    for (Key k : keys) A.push_back(randomMatrix(rng, 1 + i % 3, p.values.dim(k)));
    p.graph.emplace<LinearFactor>(keys, A, randomMatrix(rng, 1 + i % 3, 1).col(0), NoiseModel::Isotropic(1 + i % 3, 0.5));
  }
  SparseLinearSystem s(p.graph, p.values);
  s.linearize(p.values);
  const Eigen::MatrixXd J = s.denseJacobian();
  const Eigen::MatrixXd X = randomMatrix(rng, s.dimension(), 3);
  const Eigen::VectorXd y = randomMatrix(rng, s.rows(), 1).col(0);
  EXPECT_LT(relativeError(s.applyJacobian(X.col(1)), J * X.col(1)), 1e-14);
  EXPECT_LT(relativeError(s.applyJacobianToColumns(X), J * X), 1e-14);
  EXPECT_LT(relativeError(s.applyJacobianTranspose(y), J.transpose() * y), 1e-14);
  EXPECT_THROW(s.applyJacobian(Eigen::VectorXd::Zero(s.dimension() + 1)), std::invalid_argument);
  EXPECT_THROW(s.applyJacobianToColumns(Eigen::MatrixXd::Zero(s.dimension() - 1, 2)), std::invalid_argument);
  EXPECT_THROW(s.applyJacobianTranspose(Eigen::VectorXd::Zero(s.rows() + 1)), std::invalid_argument);
}

TEST(EpochSpeedups, FactorizationOfTheSameValuesIsReusedAndOfOthersRedone) {
  RandomProblem p = makeVioShapedProblem(30, 120, 11);
  SparseLinearSystem s(p.graph, p.values);
  s.linearize(p.values);
  const Eigen::MatrixXd H = s.denseHessian();
  const Eigen::VectorXd g = s.gradient();
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(s);
  chol.factorize(s);
  EXPECT_LT(relativeError(chol.solve(g), H.ldlt().solve(g)), 1e-10);
  // Damped values: a different factor, whose solve is (H + D)⁻¹ g.
  std::vector<double> damped = s.hessianValues();
  Eigen::MatrixXd Hd = H;
  for (int j = 0; j < s.dimension(); ++j) {
    damped[s.diagonalPositions()[j]] += 0.5 * (1 + j % 3);
    Hd(j, j) += 0.5 * (1 + j % 3);
  }
  chol.factorize(s, damped);
  EXPECT_LT(relativeError(chol.solve(g), Hd.ldlt().solve(g)), 1e-10);
  // Back to the undamped values, twice (the second call is the reuse).
  chol.factorize(s);
  chol.factorize(s);
  EXPECT_LT(relativeError(chol.solve(g), H.ldlt().solve(g)), 1e-10);
  // The selected inverse survives a factorization of the same values.
  sel.compute();
  chol.factorize(s);
  ASSERT_TRUE(sel.ready());
  const Eigen::MatrixXd Sigma = H.inverse();
  const int j = s.blockOffset(s.blockIndex(p.states.back()));
  EXPECT_NEAR(sel.entry(j, j), Sigma(j, j), 1e-10 * std::abs(Sigma(j, j)));
  // Other values: what was computed is of another factor, and is not read.
  chol.factorize(s, damped);
  EXPECT_FALSE(sel.ready());
  EXPECT_THROW(sel.entry(j, j), std::logic_error);
  chol.factorize(s);
  sel.compute();
  EXPECT_NEAR(sel.entry(j, j), Sigma(j, j), 1e-10 * std::abs(Sigma(j, j)));
  // Relinearized at other values: factorized again.
  Values moved = p.values;
  Eigen::VectorXd delta = Eigen::VectorXd::Constant(s.dimension(), 0.3);
  retractSystem(s, delta, moved);
  s.linearize(moved);  // a linear problem: H is the same, but so must the answer be
  chol.factorize(s);
  EXPECT_LT(relativeError(chol.solve(s.gradient()), H.ldlt().solve(s.gradient())), 1e-10);
}

TEST(EpochSpeedups, CovarianceOfTheLastOrderedStateNeedsOnlyTheTailOfTheRecursion) {
  RandomProblem p = makeVioShapedProblem(40, 200, 5);
  SparseLinearSystem s(p.graph, p.values);
  s.linearize(p.values);
  const Eigen::MatrixXd J = s.denseJacobian();
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::MatrixXd Sigma = H.inverse();
  OrderingConstraints last;
  const Key newest = p.states.back(), previous = p.states[p.states.size() - 2];
  last.groups[newest] = last.groups[previous] = 1;
  CholmodFactorization chol;
  SelectedInverse sel(chol);
  chol.analyze(s, last);
  chol.factorize(s);
  Marginals m(s, sel);
  EXPECT_FALSE(sel.ready());  // nothing computed before it is asked for
  const std::vector<int> cols = columnsOf(s, {newest, previous});
  Eigen::MatrixXd expected(cols.size(), cols.size());
  for (std::size_t a = 0; a < cols.size(); ++a)
    for (std::size_t b = 0; b < cols.size(); ++b) expected(a, b) = Sigma(cols[a], cols[b]);
  EXPECT_LT(relativeError(m.jointMarginalCovariance({newest, previous}), expected), 1e-9);
  ASSERT_TRUE(sel.ready());
  EXPECT_EQ(sel.from(), s.dimension() - static_cast<int>(cols.size()));
  // A key eliminated earlier, then the leverages: the recursion is extended as needed.
  const std::vector<int> c0 = columnsOf(s, {p.states[3]});
  Eigen::MatrixXd e0(c0.size(), c0.size());
  for (std::size_t a = 0; a < c0.size(); ++a)
    for (std::size_t b = 0; b < c0.size(); ++b) e0(a, b) = Sigma(c0[a], c0[b]);
  EXPECT_LT(relativeError(m.marginalCovariance(p.states[3]), e0), 1e-9);
  const Eigen::VectorXd h = m.leverages();
  const Eigen::VectorXd h_dense = (J * Sigma * J.transpose()).diagonal();
  EXPECT_LT(relativeError(h, h_dense), 1e-9);
  EXPECT_EQ(sel.from(), 0);
}

TEST(EpochSpeedups, UndampedStepsReachTheDenseLeastSquaresSolution) {
  RandomProblem p = makeVioShapedProblem(25, 100, 9);
  SparseLinearSystem s(p.graph, p.values);
  s.linearize(p.values);
  const Eigen::MatrixXd H = s.denseHessian();
  const Eigen::VectorXd x = -H.ldlt().solve(s.gradient());  // the linear problem's minimum from 0
  OptimizerParams params;
  params.initial_lambda = 1e-9;
  params.undamped_lambda = 1e-6;
  params.relative_cost_tolerance = 1e-12;
  NonlinearOptimizer opt(params);
  Values v = p.values;
  const OptimizerResult r = opt.optimize(p.graph, v);
  EXPECT_TRUE(r.converged()) << toString(r.termination);
  EXPECT_EQ(r.analyses, 1);
  Eigen::VectorXd got(s.dimension());
  for (int b = 0; b < s.numBlocks(); ++b) {
    const Eigen::VectorXd d = p.values.localCoordinates(s.keys()[b], v);
    got.segment(s.blockOffset(b), s.blockDim(b)) = d;
  }
  EXPECT_LT(relativeError(got, x), 1e-9);
  // The optimizer's factorization is of the undamped H (at the solution, H of a linear
  // problem): Marginals from it give the dense covariance.
  Marginals m(*opt.system(), opt.selectedInverse());
  const std::vector<int> cols = columnsOf(s, {p.states[7]});
  const Eigen::MatrixXd Sigma = H.inverse();
  Eigen::MatrixXd expected(cols.size(), cols.size());
  for (std::size_t a = 0; a < cols.size(); ++a)
    for (std::size_t b = 0; b < cols.size(); ++b) expected(a, b) = Sigma(cols[a], cols[b]);
  opt.factorization().factorize(*opt.system());
  EXPECT_LT(relativeError(m.marginalCovariance(p.states[7]), expected), 1e-9);
}
