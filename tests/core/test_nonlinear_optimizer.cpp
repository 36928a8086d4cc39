// Gauss-Newton and Levenberg-Marquardt on problems with a known optimum.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "factor_testing.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/sparse_linear_system.h"
#include "pose_graph_factors.h"

using namespace imgiv;
using namespace imgiv::testing;
using symbol_shorthand::X;

namespace {

// A loop of poses on a circle with noise-free odometry and loop closures: the optimum is
// the ground truth (cost 0), whatever the start.
struct PoseGraph {
  FactorGraph graph;
  std::vector<Pose3> truth;
};

PoseGraph makeCircle(int n, bool with_prior) {
  PoseGraph pg;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    pg.truth.emplace_back(Rot3::Exp(Eigen::Vector3d(0.1 * std::sin(3 * a), 0.05, a)),
                          Eigen::Vector3d(10 * std::cos(a), 10 * std::sin(a), std::sin(2 * a)));
  }
  auto noise = NoiseModel::Diagonal((Eigen::VectorXd(6) << 0.01, 0.01, 0.01, 0.1, 0.1, 0.1).finished());
  if (with_prior) pg.graph.emplace<PosePriorFactor>(X(0), pg.truth[0], NoiseModel::Isotropic(6, 1e-3));
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    pg.graph.emplace<PoseBetweenFactor>(X(i), X(j), pg.truth[i].inverse() * pg.truth[j], noise);
  }
  for (int i = 0; i + n / 2 < n; i += 3)  // chords across the loop
    pg.graph.emplace<PoseBetweenFactor>(X(i), X(i + n / 2), pg.truth[i].inverse() * pg.truth[i + n / 2], noise);
  return pg;
}

Values perturbed(const std::vector<Pose3>& truth, double rot_sigma, double trans_sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Values v;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    Pose3::Tangent d;
    d << rot_sigma * n(rng), rot_sigma * n(rng), rot_sigma * n(rng), trans_sigma * n(rng), trans_sigma * n(rng),
        trans_sigma * n(rng);
    v.insert(X(i), truth[i].retract(d));
  }
  return v;
}

double maxPoseError(const Values& v, const std::vector<Pose3>& truth) {
  double e = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) e = std::max(e, truth[i].localCoordinates(v.at<Pose3>(X(i))).norm());
  return e;
}

// r(x) = [x + 1, λx² + x − 1] with λ = −5: the minimum is x* = 0 (cost 1), where Gauss-Newton
// is not locally convergent (Dennis & Schnabel, Numerical Methods for Unconstrained
// Optimization, example 10.2.5) — it oscillates around x*, while LM converges.
class LargeResidualFactor final : public Factor {
 public:
  explicit LargeResidualFactor(double lambda)
      : Factor({X(0)}, NoiseModel::Isotropic(2, 1.0), SensorBlock::kOther), lambda_(lambda) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const double x = values.at<Eigen::Matrix<double, 1, 1>>(X(0))[0];
    e << x + 1.0, lambda_ * x * x + x - 1.0;
    if (H) (*H)[0] << 1.0, 2.0 * lambda_ * x + 1.0;
    return true;
  }

 private:
  double lambda_;
};

// e = x − z on a scalar key.
class ScalarPrior final : public Factor {
 public:
  ScalarPrior(Key key, double z) : Factor({key}, NoiseModel::Isotropic(1, 1.0), SensorBlock::kOther), z_(z) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e,
                     std::vector<Eigen::MatrixXd>* H) const override {
    e << values.at<Eigen::Matrix<double, 1, 1>>(keys()[0])[0] - z_;
    if (H) (*H)[0] << 1.0;
    return true;
  }

 private:
  double z_;
};

// e = x − 3 on a scalar, evaluable only for x > 100 (a landmark behind the camera): never
// evaluable on this problem, so never part of its linear system.
class EvaluableOnlyFarFactor final : public Factor {
 public:
  EvaluableOnlyFarFactor() : Factor({X(1)}, NoiseModel::Isotropic(1, 1.0), SensorBlock::kOther) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const double x = values.at<Eigen::Matrix<double, 1, 1>>(X(1))[0];
    if (!(x > 100.0)) return false;
    e << x - 3.0;
    if (H) (*H)[0] << 1.0;
    return true;
  }
};

}  // namespace

TEST(NonlinearOptimizer, AFactorThatCannotBeEvaluatedDoesNotStopLevenbergMarquardt) {
  // Priors x0 = 2 and x1 = 3 (σ = 1) from x = (−5, −7): the optimum of the evaluable factors is
  // (2, 3) with cost 0, in one Gauss-Newton step. The far-only factor is left out of the
  // system at every point; counted as ∞ in the trial costs it had made LM reject every step.
  FactorGraph graph;
  graph.emplace<ScalarPrior>(X(0), 2.0);
  graph.emplace<ScalarPrior>(X(1), 3.0);
  graph.emplace<EvaluableOnlyFarFactor>();
  Values v;
  v.insert(X(0), Eigen::Matrix<double, 1, 1>(-5.0));
  v.insert(X(1), Eigen::Matrix<double, 1, 1>(-7.0));
  OptimizerParams params;
  params.method = OptimizerParams::Method::kLevenbergMarquardt;
  const OptimizerResult r = NonlinearOptimizer(params).optimize(graph, v);
  EXPECT_TRUE(r.converged()) << toString(r.termination);
  EXPECT_NEAR((v.at<Eigen::Matrix<double, 1, 1>>(X(0))[0]), 2.0, 1e-9);
  EXPECT_NEAR((v.at<Eigen::Matrix<double, 1, 1>>(X(1))[0]), 3.0, 1e-9);
  EXPECT_NEAR(r.initial_cost, 0.5 * (49.0 + 100.0), 1e-9);
  EXPECT_LT(r.final_cost, 1e-12);
}

TEST(PoseGraphFactors, JacobiansAreCorrect) {
  const PoseGraph pg = makeCircle(12, true);
  const Values v = perturbed(pg.truth, 0.3, 1.0, 1);
  for (const auto& f : pg.graph.slots()) EXPECT_CORRECT_FACTOR_JACOBIANS(*f, v, 1e-6);
}

TEST(NonlinearOptimizer, GaussNewtonAndLevenbergMarquardtReachTheKnownOptimum) {
  const PoseGraph pg = makeCircle(30, true);
  for (auto method : {OptimizerParams::Method::kGaussNewton, OptimizerParams::Method::kLevenbergMarquardt}) {
    Values v = perturbed(pg.truth, 0.1, 0.5, 2);
    OptimizerParams params;
    params.method = method;
    NonlinearOptimizer optimizer(params);
    const OptimizerResult r = optimizer.optimize(pg.graph, v);
    EXPECT_TRUE(r.converged()) << toString(r.termination);
    EXPECT_LT(r.final_cost, 1e-12);
    EXPECT_LT(maxPoseError(v, pg.truth), 1e-6);
    EXPECT_EQ(r.analyses, 1);  // one symbolic analysis for all iterations
  }
}

TEST(NonlinearOptimizer, LevenbergMarquardtRecoversWhereGaussNewtonFails) {
  FactorGraph graph;
  graph.emplace<LargeResidualFactor>(-5.0);
  Values start;
  start.insert(X(0), Eigen::Matrix<double, 1, 1>(0.1));

  OptimizerParams gn;
  gn.method = OptimizerParams::Method::kGaussNewton;
  gn.max_iterations = 100;
  Values v_gn = start;
  const OptimizerResult r_gn = NonlinearOptimizer(gn).optimize(graph, v_gn);
  EXPECT_FALSE(r_gn.converged()) << toString(r_gn.termination);
  EXPECT_GT(std::abs(v_gn.at<Eigen::Matrix<double, 1, 1>>(X(0))[0]), 1e-3);

  OptimizerParams lm;
  lm.method = OptimizerParams::Method::kLevenbergMarquardt;
  Values v_lm = start;
  const OptimizerResult r_lm = NonlinearOptimizer(lm).optimize(graph, v_lm);
  EXPECT_TRUE(r_lm.converged()) << toString(r_lm.termination);
  EXPECT_NEAR((v_lm.at<Eigen::Matrix<double, 1, 1>>(X(0))[0]), 0.0, 1e-6);
  EXPECT_NEAR(r_lm.final_cost, 1.0, 1e-10);  // ½ (1² + (−1)²)
}

TEST(NonlinearOptimizer, LevenbergMarquardtFromABadStartOnThePoseGraph) {
  const PoseGraph pg = makeCircle(30, true);
  Values v = perturbed(pg.truth, 0.4, 3.0, 3);
  OptimizerParams params;
  params.max_iterations = 200;
  const OptimizerResult r = NonlinearOptimizer(params).optimize(pg.graph, v);
  std::cout << "LM from a bad start: " << r.iterations << " iterations, " << toString(r.termination) << "\n";
  EXPECT_TRUE(r.converged()) << toString(r.termination);
  EXPECT_LT(maxPoseError(v, pg.truth), 1e-6);
}

TEST(NonlinearOptimizer, GaugeFreedomIsReportedWithTheVariables) {
  const PoseGraph pg = makeCircle(10, false);  // no prior: six unconstrained directions
  for (auto method : {OptimizerParams::Method::kGaussNewton, OptimizerParams::Method::kLevenbergMarquardt}) {
    Values v = perturbed(pg.truth, 0.05, 0.1, 4);
    OptimizerParams params;
    params.method = method;
    try {
      NonlinearOptimizer(params).optimize(pg.graph, v);
      FAIL() << "a problem with a gauge freedom was solved";
    } catch (const RankDeficiencyError& e) {
      EXPECT_FALSE(e.keys().empty());
      EXPECT_NE(std::string(e.what()).find("rank deficient"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("x"), std::string::npos);
    }
  }
}

TEST(NonlinearOptimizer, TimeBudgetStopsTheIterations) {
  const PoseGraph pg = makeCircle(30, true);
  Values v = perturbed(pg.truth, 0.3, 1.0, 5);
  OptimizerParams params;
  params.time_budget_s = 0.0;
  const OptimizerResult r = NonlinearOptimizer(params).optimize(pg.graph, v);
  EXPECT_EQ(r.termination, OptimizerResult::Termination::kTimeBudget);
}

// A robust fit: a Huber loss downweights the outlier, and the final weights are visible.
namespace {
class ScalarObservation final : public Factor {
 public:
  ScalarObservation(double z, RobustLoss::shared_ptr loss)
      : Factor({X(0)}, NoiseModel::Isotropic(1, 1.0), SensorBlock::kOther, -1, std::move(loss)), z_(z) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e,
                     std::vector<Eigen::MatrixXd>* H) const override {
    e[0] = values.at<Eigen::Matrix<double, 1, 1>>(X(0))[0] - z_;
    if (H) (*H)[0](0, 0) = 1.0;
    return true;
  }

 private:
  double z_;
};
}  // namespace

TEST(NonlinearOptimizer, HuberIrlsConvergesToTheHuberEstimateWithVisibleWeights) {
  // Observations 0, 0, 0, 0, 100 with Huber k = 1: the estimate x solves
  // Σ ψ(x − z_i) = 0, ψ(r) = r for |r| ≤ 1 else sign(r): 4x − 1 = 0 → x = 0.25.
  FactorGraph graph;
  auto huber = std::make_shared<HuberLoss>(1.0);
  for (int i = 0; i < 4; ++i) graph.emplace<ScalarObservation>(0.0, huber);
  graph.emplace<ScalarObservation>(100.0, huber);
  Values v;
  v.insert(X(0), Eigen::Matrix<double, 1, 1>(0.0));
  OptimizerParams params;
  params.method = OptimizerParams::Method::kGaussNewton;
  params.max_iterations = 200;
  params.relative_cost_tolerance = 1e-15;
  NonlinearOptimizer(params).optimize(graph, v);
  EXPECT_NEAR((v.at<Eigen::Matrix<double, 1, 1>>(X(0))[0]), 0.25, 1e-6);
  SparseLinearSystem system(graph, v);
  system.linearize(v);
  EXPECT_NEAR(system.linearizedFactor(4).robust_weight, 1.0 / 99.75, 1e-6);
  EXPECT_DOUBLE_EQ(system.linearizedFactor(0).robust_weight, 1.0);
}
