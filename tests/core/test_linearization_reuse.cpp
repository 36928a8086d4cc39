// The stamps of revision.h and what SparseLinearSystem::linearize does with them: a factor
// whose content and variables did not change since its stored linearization keeps it, every
// other factor is evaluated again. Checked against systems without any stored linearization
// (bit for bit: keeping a linearization must give the very numbers evaluating it gives) and
// against dense JᵀJ; and the Levenberg-Marquardt trial that is linearized at once.
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "core_test_problems.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/revision.h"
#include "imgiv/core/sparse_linear_system.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

using Scalar = Eigen::Matrix<double, 1, 1>;

std::vector<double> randomStep(std::mt19937& rng, int n, double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  std::vector<double> d(static_cast<std::size_t>(n));
  for (double& x : d) x = normal(rng);
  return d;
}

int factorsTouchingKey(const FactorGraph& graph, Key key) {
  int n = 0;
  for (FactorHandle h : graph.handles()) {
    const auto& keys = graph.at(h)->keys();
    n += std::find(keys.begin(), keys.end(), key) != keys.end();
  }
  return n;
}

// H, g and the cost of system at values against a system of the same factors that has never
// linearized anything.
void expectSameAsFresh(const SparseLinearSystem& system, const FactorGraph& graph, const Values& values) {
  SparseLinearSystem fresh(graph, values, system.factorHandles());
  fresh.linearize(values);
  EXPECT_EQ(fresh.lastEvaluatedCount(), static_cast<int>(fresh.factorHandles().size()));
  EXPECT_EQ(system.hessianValues(), fresh.hessianValues());
  EXPECT_EQ(system.gradient(), fresh.gradient());
  EXPECT_EQ(system.cost(), fresh.cost());
  EXPECT_EQ(system.invalidFactors(), fresh.invalidFactors());
  for (int i = 0; i < static_cast<int>(fresh.factorHandles().size()); ++i) {
    ASSERT_EQ(system.linearizedFactor(i).valid, fresh.linearizedFactor(i).valid);
    if (!fresh.linearizedFactor(i).valid) continue;
    EXPECT_EQ(system.linearizedFactor(i).b, fresh.linearizedFactor(i).b) << "factor " << i;
    ASSERT_EQ(system.linearizedFactor(i).A.size(), fresh.linearizedFactor(i).A.size());
    for (std::size_t a = 0; a < fresh.linearizedFactor(i).A.size(); ++a)
      EXPECT_EQ(system.linearizedFactor(i).A[a], fresh.linearizedFactor(i).A[a]) << "factor " << i;
  }
}

// e = z − x on a scalar, with a measurement that can be changed (as ImuFactor's
// reintegration changes its pre-integration): the change calls markModified().
class AdjustablePrior final : public Factor {
 public:
  AdjustablePrior(Key key, double z) : Factor({key}, NoiseModel::Isotropic(1, 0.5), SensorBlock::kOther), z_(z) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e,
                     std::vector<Eigen::MatrixXd>* H) const override {
    e << values.at<Scalar>(keys()[0])[0] - z_;
    if (H) (*H)[0] << 1.0;
    return true;
  }
  void setMeasurement(double z) {
    z_ = z;
    markModified();
  }

 private:
  double z_;
};

// e = x − 1 on a scalar, evaluable only for x < 5 (a landmark that must stay in front of the camera).
class EvaluableBelowFive final : public Factor {
 public:
  explicit EvaluableBelowFive(Key key, double sigma = 1.0)
      : Factor({key}, NoiseModel::Isotropic(1, sigma), SensorBlock::kOther) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const double x = values.at<Scalar>(keys()[0])[0];
    if (!(x < 5.0)) return false;
    e << x - 1.0;
    if (H) (*H)[0] << 1.0;
    return true;
  }
};

}  // namespace

TEST(Revisions, NameTheContentOfAVariable) {
  const Key a = Symbol('a', 0), b = Symbol('b', 0);
  Values v;
  v.insert(a, Eigen::Vector3d(1.0, 2.0, 3.0));
  v.insert(b, Rot3::Exp(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_NE(v.revision(a), 0u);
  EXPECT_NE(v.revision(a), v.revision(b));
  const Revision ra = v.revision(a), rb = v.revision(b);

  Values copy(v);  // copies keep the stamps, with the contents
  EXPECT_EQ(copy.revision(a), ra);
  EXPECT_EQ(copy.revision(b), rb);
  Values assigned;
  assigned = v;  // the clone path of the assignment
  EXPECT_EQ(assigned.revision(a), ra);
  EXPECT_EQ(v.subset({b}).revision(b), rb);

  const double delta[3] = {0.0, 0.01, 0.0};
  copy.retractInPlace(b, delta);  // a change renews the stamp of that variable only
  EXPECT_NE(copy.revision(b), rb);
  EXPECT_EQ(copy.revision(a), ra);
  EXPECT_EQ(v.revision(b), rb);
  assigned = copy;  // the same-layout assignment copies the stamps too
  EXPECT_EQ(assigned.revision(b), copy.revision(b));
  EXPECT_EQ(assigned.revision(a), ra);

  v.update(a, Eigen::Vector3d(1.0, 2.0, 3.0));  // even with the same value: update renews
  EXPECT_NE(v.revision(a), ra);
  const Revision before = v.revision(b);
  v.insertOrAssign(b, Rot3());
  EXPECT_NE(v.revision(b), before);
  EXPECT_THROW(v.revision(Symbol('c', 0)), ValuesError);
  EXPECT_NE(newRevision(), newRevision());
}

TEST(LinearizationReuse, OnlyTheFactorsThatMovedAreEvaluatedAgain) {
  // The next window's system on the last one's storage (a factor removed, one added), with one
  // state moved: only the factors on that state and the new factor are evaluated; H, g and the
  // cost are those of a fresh system, bit for bit, and H = JᵀJ.
  std::mt19937 rng(21);
  RandomProblem p = makeVioShapedProblem(12, 30, 6);
  SparseLinearSystem first(p.graph, p.values);
  first.linearize(p.values);
  EXPECT_EQ(first.lastEvaluatedCount(), static_cast<int>(p.graph.size()));

  p.graph.remove(p.graph.handles()[4]);
  p.values.insert(Symbol('z', 0), Scalar(1.0));  // a new variable with a new factor
  p.graph.emplace<AdjustablePrior>(Symbol('z', 0), 0.3);
  const Key moved = p.states[6];
  p.values.retractInPlace(moved, randomStep(rng, p.values.dim(moved), 0.2).data());
  SparseLinearSystem next(p.graph, p.values);
  next.reuseStorageOf(first);
  next.linearize(p.values);
  EXPECT_EQ(next.lastEvaluatedCount(), factorsTouchingKey(p.graph, moved) + 1);
  expectSameAsFresh(next, p.graph, p.values);
  const Eigen::MatrixXd J = next.denseJacobian();
  EXPECT_LT((next.denseHessian() - J.transpose() * J).norm(), 1e-12 * J.squaredNorm());

  // At a copy of the values (the stamps come along): nothing to evaluate.
  const Values copy = p.values;
  next.linearize(copy);
  EXPECT_EQ(next.lastEvaluatedCount(), 0);
  expectSameAsFresh(next, p.graph, copy);

  // Told to forget (what the benchmarks do to time full linearizations): everything is evaluated.
  next.forgetLinearizations();
  next.linearize(copy);
  EXPECT_EQ(next.lastEvaluatedCount(), static_cast<int>(p.graph.size()));
  expectSameAsFresh(next, p.graph, copy);

  // Every variable moved (a Gauss-Newton step): everything is evaluated.
  Values stepped = p.values;
  for (Key k : stepped.keys()) stepped.retractInPlace(k, randomStep(rng, stepped.dim(k), 0.05).data());
  next.linearize(stepped);
  EXPECT_EQ(next.lastEvaluatedCount(), static_cast<int>(p.graph.size()));
  expectSameAsFresh(next, p.graph, stepped);
}

TEST(LinearizationReuse, AModifiedFactorIsEvaluatedAgain) {
  FactorGraph graph;
  const Key x = Symbol('x', 0), y = Symbol('y', 0);
  auto prior = graph.emplace<AdjustablePrior>(x, 1.0);
  graph.emplace<AdjustablePrior>(y, -2.0);
  Values v;
  v.insert(x, Scalar(0.5));
  v.insert(y, Scalar(0.0));
  SparseLinearSystem s(graph, v);
  s.linearize(v);
  const double cost_before = s.cost();
  EXPECT_DOUBLE_EQ(cost_before, 0.5 * (1.0 + 16.0));  // ((0.5 − 1) / 0.5)² + ((0 + 2) / 0.5)²

  std::static_pointer_cast<AdjustablePrior>(graph.at(prior))->setMeasurement(3.5);
  s.linearize(v);
  EXPECT_EQ(s.lastEvaluatedCount(), 1);
  EXPECT_DOUBLE_EQ(s.cost(), 0.5 * (36.0 + 16.0));  // ((0.5 − 3.5) / 0.5)² + 16
  expectSameAsFresh(s, graph, v);
}

TEST(LinearizationReuse, AnotherFactorUnderTheSameHandleIsEvaluated) {
  // The estimator compacts its graph now and then: the same handles then name other factors.
  // Storage taken over by handle must not pass one factor's linearization off as another's.
  RandomProblem p = makeVioShapedProblem(10, 20, 8);
  SparseLinearSystem first(p.graph, p.values);
  first.linearize(p.values);
  FactorGraph shuffled;
  const std::vector<FactorHandle> handles = p.graph.handles();
  for (auto it = handles.rbegin(); it != handles.rend(); ++it) shuffled.add(p.graph.at(*it));

  // Two factors on the same variable under exchanged handles: only the factors' own stamps
  // tell their linearizations apart.
  const Key z = Symbol('z', 0);
  Values vz;
  vz.insert(z, Scalar(0.0));
  auto f1 = std::make_shared<AdjustablePrior>(z, 1.0), f2 = std::make_shared<AdjustablePrior>(z, -4.0);
  FactorGraph pair, exchanged;
  pair.add(f1);
  pair.add(f2);
  exchanged.add(f2);
  exchanged.add(f1);
  SparseLinearSystem before(pair, vz), after(exchanged, vz);
  before.linearize(vz);
  after.reuseStorageOf(before);
  after.linearize(vz);
  EXPECT_EQ(after.lastEvaluatedCount(), 2);
  expectSameAsFresh(after, exchanged, vz);
  SparseLinearSystem next(shuffled, p.values);
  next.reuseStorageOf(first);
  next.linearize(p.values);
  // Only a factor that landed under its own old handle (the middle one, when the count is odd)
  // can keep its linearization.
  EXPECT_GE(next.lastEvaluatedCount(), static_cast<int>(handles.size()) - 1);
  expectSameAsFresh(next, shuffled, p.values);
}

TEST(LinearizationReuse, TheOptimizerEndsLinearizedAtItsSolution) {
  // LM linearizes each trial point at once and goes back when the step is rejected. From
  // x = −10 the prior x = 12 pulls the undamped step past x = 5, where the second factor
  // cannot be evaluated: such steps are rejected (+∞), λ grows, and LM stops below 5 with
  // every factor evaluable. Whatever the path, the system left behind is the linearization at
  // the final values.
  FactorGraph graph;
  const Key x = Symbol('x', 0);
  graph.emplace<AdjustablePrior>(x, 12.0);
  graph.emplace<EvaluableBelowFive>(x);
  Values v;
  v.insert(x, Scalar(-10.0));
  OptimizerParams params;
  params.method = OptimizerParams::Method::kLevenbergMarquardt;
  params.initial_lambda = 1e-9;
  params.max_iterations = 50;
  NonlinearOptimizer optimizer(params);
  const OptimizerResult r = optimizer.optimize(graph, v);
  const double x_final = v.at<Scalar>(x)[0];
  EXPECT_LT(x_final, 5.0);
  EXPECT_GT(x_final, 0.0);
  EXPECT_GT(r.final_lambda, params.initial_lambda);  // steps were rejected
  ASSERT_NE(optimizer.system(), nullptr);
  EXPECT_TRUE(optimizer.system()->invalidFactors().empty());
  expectSameAsFresh(*optimizer.system(), graph, v);
  EXPECT_DOUBLE_EQ(r.final_cost, 0.5 * (std::pow((x_final - 12.0) / 0.5, 2) + std::pow(x_final - 1.0, 2)));
}

TEST(LinearizationReuse, AFactorThatBecomesEvaluableAtTheTrialIsNotInItsCost) {
  // From x = 10 the second factor (σ = 0.01, pulling to 1) cannot be evaluated: the model is the
  // prior's alone (pulling to 0), and its step is compared with the trial's cost over the same
  // factors. Counting the newly evaluable factor there (0.5 · 100² at x = 0) rejected every step
  // into x < 5; with like compared with like the step is taken and LM reaches the joint
  // optimum x* = (0 · 1 + 1 · 10⁴) / (1 + 10⁴).
  FactorGraph graph;
  const Key x = Symbol('x', 0);
  graph.emplace<AdjustablePrior>(x, 0.0);
  graph.emplace<EvaluableBelowFive>(x, 0.01);
  Values v;
  v.insert(x, Scalar(10.0));
  OptimizerParams params;
  params.method = OptimizerParams::Method::kLevenbergMarquardt;
  params.initial_lambda = 1e-9;
  params.max_iterations = 20;
  NonlinearOptimizer optimizer(params);
  optimizer.optimize(graph, v);
  // AdjustablePrior's σ is 0.5: weights 4 and 10⁴.
  EXPECT_NEAR(v.at<Scalar>(x)[0], 1e4 / (4.0 + 1e4), 1e-9);
  expectSameAsFresh(*optimizer.system(), graph, v);
}

TEST(LinearizationReuse, SmallFactorKernelsOfEveryBlockSizeAssembleAsDenseAtA) {
  // The accumulation's kernels fixed at compile time for blocks of 1, 3, 4 and 6 columns and
  // 1- and 2-row factors, and the run-time path for the other sizes (2, 5, 9), in diagonal and
  // off-diagonal pairs, keys listed out of order: H = JᵀJ and g = Jᵀb.
  std::mt19937 rng(31);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int dims[] = {1, 2, 3, 4, 5, 6, 9};
  Values v;
  std::vector<Key> keys;
  for (int i = 0; i < 14; ++i) {
    const Key k = Symbol('k', i);
    insertZeroVector(v, k, dims[i % 7]);
    keys.push_back(k);
  }
  FactorGraph graph;
  for (int i = 0; i < 60; ++i) {
    const int rows = 1 + i % 3;  // 1, 2 (the fixed kernels) and 3 (the run-time path)
    std::vector<Key> fk{keys[(i * 5 + 3) % 14], keys[(i * 3) % 14]};
    if (fk[0] == fk[1]) fk.pop_back();
    if (i % 4 == 0 && keys[(i + 7) % 14] != fk[0] && (fk.size() == 1 || keys[(i + 7) % 14] != fk[1]))
      fk.push_back(keys[(i + 7) % 14]);
    std::vector<Eigen::MatrixXd> A;
    for (Key k : fk) {
      Eigen::MatrixXd M(rows, v.dim(k));
      for (int r = 0; r < M.rows(); ++r)
        for (int c = 0; c < M.cols(); ++c) M(r, c) = normal(rng);
      A.push_back(M);
    }
    Eigen::VectorXd z(rows);
    for (int r = 0; r < rows; ++r) z[r] = normal(rng);
    graph.emplace<LinearFactor>(fk, A, z, NoiseModel::Isotropic(rows, 0.8));
  }
  for (Key k : keys) v.retractInPlace(k, randomStep(rng, v.dim(k), 1.0).data());
  SparseLinearSystem s(graph, v);
  s.linearize(v);
  const Eigen::MatrixXd J = s.denseJacobian();
  const Eigen::VectorXd b = s.whitenedErrors();
  EXPECT_LT((s.denseHessian() - J.transpose() * J).norm(), 1e-13 * (J.transpose() * J).norm());
  EXPECT_LT((s.gradient() - J.transpose() * b).norm(), 1e-13 * (J.transpose() * b).norm());
}
