// FixedLagSmoother against full batch solutions of the whole graph (never marginalized):
// exact on a linear-Gaussian chain (marginalization of a linear problem is exact), close on a
// nonlinear Pose3 chain; dropping of variables without factors, the two kinds of lag, input
// errors, and the reuse of the symbolic analysis by a window whose shape repeats. The update
// controls against dense batch solutions too: variables without a timestamp and
// marginalize_keys, factors removed in the update that marginalizes, updates that do not
// solve, optimizer parameters changed between updates; and the graph's slots over a long run.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "imgiv/core/fixed_lag_smoother.h"
#include "imgiv/core/linear_prior_factor.h"
#include "pose_graph_factors.h"

using namespace imgiv;
using namespace imgiv::testing;
using symbol_shorthand::V;
using symbol_shorthand::X;

namespace {

// A linear factor with an isotropic σ, kept with the pieces the dense reference needs.
struct LinearMeasurement {
  std::vector<Key> keys;
  std::vector<Eigen::MatrixXd> A;
  Eigen::VectorXd z;
  double sigma;
  Factor::shared_ptr factor() const {
    return std::make_shared<LinearFactor>(keys, A, z, NoiseModel::Isotropic(static_cast<int>(z.size()), sigma));
  }
};

// The dense least-squares solution of all the measurements over 2-vector variables:
// x = (JᵀJ)⁻¹ Jᵀ z and Σ = (JᵀJ)⁻¹ with J, z whitened, and the column of each key.
struct DenseSolution {
  std::map<Key, int> column;
  Eigen::VectorXd x;
  Eigen::MatrixXd covariance;
  Eigen::VectorXd at(Key k) const { return x.segment(column.at(k), 2); }
  Eigen::MatrixXd covarianceOf(const std::vector<Key>& keys) const {
    Eigen::MatrixXd S(2 * keys.size(), 2 * keys.size());
    for (std::size_t a = 0; a < keys.size(); ++a)
      for (std::size_t b = 0; b < keys.size(); ++b) S.block<2, 2>(2 * a, 2 * b) = covariance.block<2, 2>(column.at(keys[a]), column.at(keys[b]));
    return S;
  }
};

DenseSolution denseSolve(const std::vector<LinearMeasurement>& measurements) {
  DenseSolution s;
  int rows = 0;
  for (const auto& m : measurements) {
    rows += static_cast<int>(m.z.size());
    for (Key k : m.keys) s.column.emplace(k, 0);
  }
  int n = 0;
  for (auto& [k, c] : s.column) c = (n += 2) - 2;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, n);
  Eigen::VectorXd z(rows);
  int r = 0;
  for (const auto& m : measurements) {
    const int mr = static_cast<int>(m.z.size());
    for (std::size_t i = 0; i < m.keys.size(); ++i) J.block(r, s.column.at(m.keys[i]), mr, 2) = m.A[i] / m.sigma;
    z.segment(r, mr) = m.z / m.sigma;
    r += mr;
  }
  s.covariance = (J.transpose() * J).inverse();
  s.x = s.covariance * (J.transpose() * z);
  return s;
}

// The linear chain: a prior on x0, between factors x_{k−1} → x_k, a 1-row measurement of every
// x_k and a 2-row one of every third, all with random matrices near the identity.
class LinearChain {
 public:
  explicit LinearChain(unsigned seed) : rng_(seed) {}
  // The measurements that arrive with x_k.
  std::vector<LinearMeasurement> step(int k) {
    std::vector<LinearMeasurement> out;
    if (k == 0) out.push_back({{X(0)}, {Eigen::Matrix2d::Identity() + 0.1 * random(2, 2)}, random(2, 1), 1.0});
    else out.push_back({{X(k - 1), X(k)}, {-Eigen::Matrix2d::Identity() + 0.2 * random(2, 2), Eigen::Matrix2d::Identity() + 0.2 * random(2, 2)}, random(2, 1), 0.3});
    out.push_back({{X(k)}, {random(1, 2)}, random(1, 1), 0.5});
    if (k % 3 == 0) out.push_back({{X(k)}, {Eigen::Matrix2d::Identity() + 0.3 * random(2, 2)}, random(2, 1), 0.8});
    return out;
  }
  Eigen::Vector2d initialGuess() { return random(2, 1); }

 private:
  Eigen::MatrixXd random(int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = normal_(rng_);
    return M;
  }
  std::mt19937 rng_;
  std::normal_distribution<double> normal_;
};

// Gauss-Newton to convergence (one step on a linear problem); the lag in keyframes when given.
FixedLagSmootherParams gaussNewtonParams(std::optional<int> lag_keyframes = std::nullopt) {
  FixedLagSmootherParams p;
  p.lag_keyframes = lag_keyframes;
  p.optimizer.method = OptimizerParams::Method::kGaussNewton;
  p.optimizer.max_iterations = 10;
  p.optimizer.relative_cost_tolerance = 1e-14;
  p.optimizer.step_tolerance = 1e-12;
  return p;
}

FactorGraph graphOf(const std::vector<LinearMeasurement>& measurements) {
  FactorGraph g;
  for (const auto& m : measurements) g.add(m.factor());
  return g;
}

}  // namespace

TEST(FixedLagSmoother, LinearChainEqualsTheFullBatchSolutionAndCovariance) {
  FixedLagSmoother smoother(gaussNewtonParams(4));
  LinearChain chain(5);
  std::vector<LinearMeasurement> all;
  for (int k = 0; k < 25; ++k) {
    const std::vector<LinearMeasurement> arrived = chain.step(k);
    all.insert(all.end(), arrived.begin(), arrived.end());
    Values v;
    v.insert(X(k), chain.initialGuess());
    const FixedLagSmootherResult r = smoother.update(graphOf(arrived), v, {{X(k), 0.1 * k}});
    ASSERT_TRUE(r.optimizer.converged()) << toString(r.optimizer.termination);
    EXPECT_EQ(r.new_factor_handles.size(), arrived.size());
    if (k >= 4) EXPECT_EQ(r.marginalized_keys, std::vector<Key>{X(k - 4)});
    else EXPECT_TRUE(r.marginalized_keys.empty());

    const DenseSolution batch = denseSolve(all);
    const std::vector<Key> window = smoother.values().keys();
    ASSERT_EQ(window.size(), static_cast<std::size_t>(std::min(k + 1, 4)));
    EXPECT_EQ(window.front(), X(std::max(0, k - 3)));
    Marginals marginals = smoother.marginals();
    for (Key key : window) {
      const Eigen::Vector2d x = smoother.calculateEstimate<Eigen::Vector2d>(key);
      EXPECT_LT((x - batch.at(key)).norm(), 1e-9 * std::max(1.0, batch.at(key).norm())) << keyToString(key);
      EXPECT_LT(relativeError(marginals.marginalCovariance(key), batch.covarianceOf({key})), 1e-9) << keyToString(key);
    }
    EXPECT_LT(relativeError(marginals.jointMarginalCovariance(window), batch.covarianceOf(window)), 1e-9);
  }
  // The marginalized information is in one prior, on the oldest variable of the window.
  int priors = 0;
  for (const auto& f : smoother.graph().slots())
    if (f && dynamic_cast<const LinearPriorFactor*>(f.get())) {
      ++priors;
      EXPECT_EQ(f->keys(), std::vector<Key>{smoother.values().keys().front()});
    }
  EXPECT_EQ(priors, 1);
}

TEST(FixedLagSmoother, ASlidingWindowOfTheSameShapeReusesTheSymbolicAnalysis) {
  FixedLagSmoother smoother(gaussNewtonParams(4));
  LinearChain chain(6);
  FixedLagSmootherResult r;
  const int updates = 40;
  for (int k = 0; k < updates; ++k) {
    Values v;
    v.insert(X(k), chain.initialGuess());
    r = smoother.update(graphOf(chain.step(k)), v, {{X(k), 0.1 * k}});
    // The window grows through four shapes (1 … 4 variables in a chain), then slides: the
    // prior on the oldest variable, new keys each time, the same block shape.
    if (k < 4) EXPECT_FALSE(r.analysis_reused) << "update " << k;
    else EXPECT_TRUE(r.analysis_reused) << "update " << k;
  }
  EXPECT_EQ(r.analyses, 4);
  EXPECT_EQ(r.analysis_reuses, updates - 4);
}

namespace {

struct BatchComparison {
  double max_step = 0.0;       // max over the window of |batch ⊖ smoother| (rad and m together)
  double max_covariance = 0.0;  // max relative error of the window's marginal covariances
  double truncated_step = 0.0;  // the same for a window of its own factors only (no prior)
};

// Poses along a helix; odometry (relative poses) between consecutive poses and loose absolute
// pose measurements on every other one, all σ times noise_scale, noise from a fixed seed. The
// smoother (lag 2 s, five poses at 0.5 s) against the batch over every factor.
BatchComparison poseChainAgainstBatch(double noise_scale) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  auto noisy = [&](const Pose3& T, double sigma_r, double sigma_t) {
    Pose3::Tangent d;
    for (int i = 0; i < 6; ++i) d[i] = normal(rng) * (i < 3 ? sigma_r : sigma_t);
    return T.retract(d);
  };
  auto truth = [](int k) {
    const Rot3 R = Rot3::Exp(Eigen::Vector3d(0.05 * std::sin(0.3 * k), 0.04, 0.25 * k));
    return Pose3(R, Eigen::Vector3d(5.0 * std::cos(0.25 * k), 5.0 * std::sin(0.25 * k), 0.1 * k));
  };
  auto sigmas = [](double r, double t) { return (Eigen::VectorXd(6) << r, r, r, t, t, t).finished(); };
  const double sr_odo = 0.02 * noise_scale, st_odo = 0.1 * noise_scale;
  const double sr_abs = 0.2 * noise_scale, st_abs = 1.0 * noise_scale;
  FixedLagSmootherParams params;
  params.lag_s = 2.0;
  params.optimizer.relative_cost_tolerance = 1e-14;
  params.optimizer.step_tolerance = 1e-12;
  FixedLagSmoother smoother(params);
  FactorGraph all;
  Values initial;
  for (int k = 0; k < 30; ++k) {
    FactorGraph arrived;
    Values v;
    if (k == 0) {
      arrived.emplace<PosePriorFactor>(X(0), truth(0), NoiseModel::Isotropic(6, 0.01));
      v.insert(X(0), truth(0));
    } else {
      const Pose3 odo = noisy(truth(k - 1).inverse() * truth(k), sr_odo, st_odo);
      arrived.emplace<PoseBetweenFactor>(X(k - 1), X(k), odo, NoiseModel::Diagonal(sigmas(sr_odo, st_odo)));
      v.insert(X(k), smoother.calculateEstimate<Pose3>(X(k - 1)) * odo);
    }
    if (k % 2 == 1)
      arrived.emplace<PosePriorFactor>(X(k), noisy(truth(k), sr_abs, st_abs), NoiseModel::Diagonal(sigmas(sr_abs, st_abs)));
    for (const auto& f : arrived.slots()) all.add(f);
    initial.insert(X(k), v.at<Pose3>(X(k)));
    const FixedLagSmootherResult r = smoother.update(arrived, v, {{X(k), 0.5 * k}});
    EXPECT_TRUE(r.optimizer.converged()) << toString(r.optimizer.termination);
  }
  // The batch over every factor, from the smoother's own initial guesses.
  NonlinearOptimizer batch(params.optimizer);
  Values full = initial;
  EXPECT_TRUE(batch.optimize(all, full).converged());
  Marginals batch_marginals(all, full);
  Marginals marginals = smoother.marginals();
  const std::vector<Key> window = smoother.values().keys();
  EXPECT_EQ(window.size(), 5u);  // t ≥ 14.5 − 2
  BatchComparison c;
  for (Key key : window) {
    c.max_step = std::max(c.max_step, full.at<Pose3>(key).localCoordinates(smoother.calculateEstimate<Pose3>(key)).norm());
    c.max_covariance = std::max(c.max_covariance, relativeError(marginals.marginalCovariance(key), batch_marginals.marginalCovariance(key)));
  }
  FactorGraph window_only;
  for (const auto& f : all.slots()) {
    bool inside = true;
    for (Key key : f->keys()) inside &= std::find(window.begin(), window.end(), key) != window.end();
    if (inside) window_only.add(f);
  }
  Values truncated = full.subset(window);
  NonlinearOptimizer truncated_solve(params.optimizer);
  truncated_solve.optimize(window_only, truncated);
  for (Key key : window)
    c.truncated_step = std::max(c.truncated_step, full.at<Pose3>(key).localCoordinates(truncated.at<Pose3>(key)).norm());
  return c;
}

}  // namespace

TEST(FixedLagSmoother, NonlinearPoseChainIsCloseToTheFullBatchSolution) {
  // The marginalized factors are linearized at their estimate of the time (first estimates),
  // the batch at its final one: the estimates differ at second order in the noise (measured
  // 1.2e-2 at the full noise, 1.0e-4 at a tenth of it), the covariances at first order
  // (1.7e-2, 1.7e-3 relative). An error in the prior would leave a first-order difference;
  // dropping the marginalized information (a window of its own factors) moves the estimate by
  // 0.7 m.
  const BatchComparison full = poseChainAgainstBatch(1.0), tenth = poseChainAgainstBatch(0.1);
  std::cout << "max |smoother ⊖ batch| " << full.max_step << " (a tenth of the noise: " << tenth.max_step
            << "), covariance " << full.max_covariance << " (" << tenth.max_covariance << "), truncated window "
            << full.truncated_step << "\n";
  EXPECT_LT(full.max_step, 0.03);
  EXPECT_LT(full.max_covariance, 0.04);
  EXPECT_LT(tenth.max_step, full.max_step / 30.0);  // second order: 1/100
  EXPECT_LT(tenth.max_covariance, 0.004);
  EXPECT_GT(full.truncated_step, 20.0 * full.max_step);
}

TEST(FixedLagSmoother, AVariableWhoseFactorsAllLeaveIsDropped) {
  FixedLagSmoother smoother(gaussNewtonParams(10));
  LinearChain chain(8);
  std::vector<FactorHandle> landmark_factors;
  for (int k = 0; k < 3; ++k) {
    FactorGraph arrived = graphOf(chain.step(k));
    Values v;
    v.insert(X(k), chain.initialGuess());
    FixedLagSmoother::KeyTimestamps stamps{{X(k), 1.0 * k}};
    if (k == 1) {  // a second variable seen by one factor only
      v.insert(V(1), Eigen::Vector2d(0.0, 0.0));
      stamps[V(1)] = 1.0;
      arrived.add(LinearMeasurement{{X(1), V(1)}, {Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()}, Eigen::Vector2d(1.0, 2.0), 0.5}.factor());
    }
    const FixedLagSmootherResult r = smoother.update(arrived, v, stamps);
    if (k == 1) landmark_factors.push_back(r.new_factor_handles.back());
  }
  ASSERT_TRUE(smoother.values().exists(V(1)));
  // Its one factor removed (an excluded measurement): V(1) leaves, and the solve goes on.
  FixedLagSmootherResult r;
  ASSERT_NO_THROW(r = smoother.update(FactorGraph(), Values(), {}, landmark_factors));
  EXPECT_EQ(r.dropped_keys, std::vector<Key>{V(1)});
  EXPECT_FALSE(smoother.values().exists(V(1)));
  EXPECT_FALSE(smoother.timestamps().count(V(1)));
  EXPECT_FALSE(smoother.graph().contains(landmark_factors[0]));
  EXPECT_TRUE(r.optimizer.converged());
  EXPECT_EQ(smoother.values().size(), 3u);
}

TEST(FixedLagSmoother, LagInKeyframesCountsDistinctTimestampsAndLagInSecondsCountsTime) {
  // Two variables a keyframe (x_k and v_k at the same time), keyframes at irregular times.
  const std::vector<double> times{0.0, 0.4, 1.0, 1.1, 1.15, 3.0};
  auto run = [&](FixedLagSmootherParams params) {
    FixedLagSmoother smoother(params);
    LinearChain chain(9);
    std::vector<std::vector<Key>> windows;
    for (int k = 0; k < static_cast<int>(times.size()); ++k) {
      FactorGraph arrived = graphOf(chain.step(k));
      arrived.add(LinearMeasurement{{X(k), V(k)}, {Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()}, Eigen::Vector2d(0.5, 1.0), 0.5}.factor());
      Values v;
      v.insert(X(k), chain.initialGuess());
      v.insert(V(k), chain.initialGuess());
      smoother.update(arrived, v, {{X(k), times[k]}, {V(k), times[k]}});
      windows.push_back(smoother.values().keys());
    }
    return windows;
  };
  auto keysAt = [](std::initializer_list<int> ks) {
    std::vector<Key> out;
    for (int k : ks) out.push_back(V(k));
    for (int k : ks) out.push_back(X(k));
    return out;  // key order: 'v' before 'x'
  };
  const auto kf = run(gaussNewtonParams(3));
  EXPECT_EQ(kf[1], keysAt({0, 1}));
  EXPECT_EQ(kf[2], keysAt({0, 1, 2}));
  EXPECT_EQ(kf[3], keysAt({1, 2, 3}));
  EXPECT_EQ(kf[5], keysAt({3, 4, 5}));
  FixedLagSmootherParams by_seconds = gaussNewtonParams();
  by_seconds.lag_s = 0.8;
  const auto sec = run(by_seconds);
  EXPECT_EQ(sec[1], keysAt({0, 1}));      // 0.0 ≥ 0.4 − 0.8
  EXPECT_EQ(sec[2], keysAt({1, 2}));      // 0.0 < 1.0 − 0.8 ≤ 0.4
  EXPECT_EQ(sec[4], keysAt({1, 2, 3, 4}));  // 0.4 ≥ 1.15 − 0.8
  EXPECT_EQ(sec[5], keysAt({5}));         // everything before 2.2 leaves
}

TEST(FixedLagSmoother, RejectsBadParametersAndInputBeforeChangingAnything) {
  FixedLagSmootherParams none;
  EXPECT_THROW(FixedLagSmoother{none}, std::invalid_argument);
  FixedLagSmootherParams both;
  both.lag_s = 1.0;
  both.lag_keyframes = 3;
  EXPECT_THROW(FixedLagSmoother{both}, std::invalid_argument);
  FixedLagSmootherParams negative;
  negative.lag_s = -1.0;
  EXPECT_THROW(FixedLagSmoother{negative}, std::invalid_argument);
  FixedLagSmootherParams zero_frames;
  zero_frames.lag_keyframes = 0;
  EXPECT_THROW(FixedLagSmoother{zero_frames}, std::invalid_argument);
  try {
    FixedLagSmoother{none};
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lag_s"), std::string::npos) << e.what();
  }

  FixedLagSmoother smoother(gaussNewtonParams(3));
  EXPECT_THROW(smoother.marginals(), std::logic_error);  // nothing solved yet
  LinearChain chain(10);
  Values v0;
  v0.insert(X(0), chain.initialGuess());
  const FixedLagSmootherResult first = smoother.update(graphOf(chain.step(0)), v0, {{X(0), 0.0}});
  const std::size_t factors = smoother.graph().size(), values = smoother.values().size();
  Values v1;
  v1.insert(X(1), chain.initialGuess());
  const FactorGraph step1 = graphOf(chain.step(1));
  EXPECT_THROW(smoother.update(step1, v1, {{X(1), 1.0}, {X(7), 1.0}}), std::invalid_argument);      // unknown key
  EXPECT_THROW(smoother.update(step1, v1, {{X(1), std::nan("")}}), std::invalid_argument);          // not finite
  EXPECT_THROW(smoother.update(FactorGraph(), v0, {{X(0), 1.0}}), std::invalid_argument);           // already there
  EXPECT_THROW(smoother.update(step1, Values(), {}), std::invalid_argument);                        // X(1) has no value
  EXPECT_THROW(smoother.update(step1, v1, {{X(1), 1.0}}, {999}), std::invalid_argument);            // no such factor
  const FactorHandle h = first.new_factor_handles.front();
  EXPECT_THROW(smoother.update(step1, v1, {{X(1), 1.0}}, {h, h}), std::invalid_argument);           // twice
  FixedLagSmootherUpdateParams unknown_marginal;
  unknown_marginal.marginalize_keys = {X(7)};
  EXPECT_THROW(smoother.update(step1, v1, {{X(1), 1.0}}, unknown_marginal), std::invalid_argument);  // no such key
  EXPECT_EQ(smoother.graph().size(), factors);
  EXPECT_EQ(smoother.values().size(), values);
  EXPECT_NO_THROW(smoother.marginals());  // the earlier solve is still the window's
  // A timestamp of a variable in the window can be updated.
  EXPECT_NO_THROW(smoother.update(step1, v1, {{X(1), 1.0}, {X(0), 0.5}}));
  EXPECT_EQ(smoother.timestamps().at(X(0)), 0.5);
}

namespace {

// The marginal covariance and estimate of the window against the dense solution of `kept`.
void expectWindowEqualsBatch(FixedLagSmoother& smoother, const std::vector<LinearMeasurement>& kept) {
  const DenseSolution batch = denseSolve(kept);
  Marginals marginals = smoother.marginals();
  const std::vector<Key> window = smoother.values().keys();
  for (Key key : window) {
    const Eigen::Vector2d x = smoother.calculateEstimate<Eigen::Vector2d>(key);
    EXPECT_LT((x - batch.at(key)).norm(), 1e-9 * std::max(1.0, batch.at(key).norm())) << keyToString(key);
  }
  EXPECT_LT(relativeError(marginals.jointMarginalCovariance(window), batch.covarianceOf(window)), 1e-9);
}

}  // namespace

TEST(FixedLagSmoother, AVariableWithoutTimestampStaysUntilNamedInMarginalizeKeys) {
  // A linear chain with lag 3 and a variable V(0) without a timestamp (a calibration) that
  // every x_k's measurement also sees: it stays past the lag; named at update 12, it is
  // marginalized with the variable that leaves by the lag, into the prior.
  FixedLagSmoother smoother(gaussNewtonParams(3));
  LinearChain chain(21);
  std::vector<LinearMeasurement> all;
  for (int k = 0; k < 16; ++k) {
    std::vector<LinearMeasurement> arrived = chain.step(k);
    arrived.push_back({{X(k), V(0)}, {Eigen::Matrix2d::Identity(), 0.5 * Eigen::Matrix2d::Identity()}, Eigen::Vector2d(0.1 * k, -0.2), 0.7});
    if (k > 12) arrived.pop_back();  // V(0) has left: nothing observes it any more
    all.insert(all.end(), arrived.begin(), arrived.end());
    Values v;
    v.insert(X(k), chain.initialGuess());
    if (k == 0) v.insert(V(0), Eigen::Vector2d(0.0, 0.0));
    FixedLagSmootherUpdateParams params;
    if (k == 12) params.marginalize_keys = {V(0)};
    const FixedLagSmootherResult r = smoother.update(graphOf(arrived), v, {{X(k), 1.0 * k}}, params);
    ASSERT_TRUE(r.optimizer.converged());
    EXPECT_FALSE(smoother.timestamps().count(V(0)));
    EXPECT_EQ(smoother.values().exists(V(0)), k < 12) << k;
    if (k == 12) {
      EXPECT_EQ(r.marginalized_keys, (std::vector<Key>{V(0), X(9)}));
    } else if (k >= 3) {
      EXPECT_EQ(r.marginalized_keys, std::vector<Key>{X(k - 3)});
    }
    // Marginalization of a linear problem is exact: the window's marginals are the batch's.
    expectWindowEqualsBatch(smoother, all);
  }
}

TEST(FixedLagSmoother, FactorsRemovedInTheMarginalizingUpdateLeaveNoInformationInThePrior) {
  // Each update removes the 1-row measurement of the variable that leaves by the lag in it:
  // the window then equals the batch of every measurement but the removed ones.
  FixedLagSmoother smoother(gaussNewtonParams(3));
  LinearChain chain(22);
  std::vector<LinearMeasurement> kept;
  std::vector<int> one_row_of;     // per measurement of kept: k when it is x_k's 1-row one, else -1
  std::map<int, FactorHandle> one_row;  // x_k's 1-row measurement in the graph
  for (int k = 0; k < 12; ++k) {
    const std::vector<LinearMeasurement> arrived = chain.step(k);
    FixedLagSmootherUpdateParams params;
    if (k >= 3) {
      params.factors_to_remove = {one_row.at(k - 3)};
      const auto it = std::find(one_row_of.begin(), one_row_of.end(), k - 3);
      kept.erase(kept.begin() + (it - one_row_of.begin()));
      one_row_of.erase(it);
    }
    for (std::size_t i = 0; i < arrived.size(); ++i) {
      kept.push_back(arrived[i]);
      one_row_of.push_back(i == 1 ? k : -1);  // step(k)'s second measurement
    }
    Values v;
    v.insert(X(k), chain.initialGuess());
    const FixedLagSmootherResult r = smoother.update(graphOf(arrived), v, {{X(k), 1.0 * k}}, params);
    one_row[k] = r.new_factor_handles[1];
    if (k >= 3) {
      EXPECT_EQ(r.marginalized_keys, std::vector<Key>{X(k - 3)});
      EXPECT_FALSE(r.marginalized_factors.empty());
    }
    expectWindowEqualsBatch(smoother, kept);
  }
}

TEST(FixedLagSmoother, AnUpdateThatDoesNotSolveIsSolvedByTheNext) {
  // Two smoothers over one chain: one update each keyframe, or an unsolved update with the
  // keyframe and an empty one that solves. Same window, same estimate.
  FixedLagSmoother once(gaussNewtonParams(3)), twice(gaussNewtonParams(3));
  LinearChain chain(23);
  std::vector<LinearMeasurement> all;
  for (int k = 0; k < 8; ++k) {
    const std::vector<LinearMeasurement> arrived = chain.step(k);
    all.insert(all.end(), arrived.begin(), arrived.end());
    Values v;
    v.insert(X(k), chain.initialGuess());
    once.update(graphOf(arrived), v, {{X(k), 1.0 * k}});
    FixedLagSmootherUpdateParams unsolved;
    unsolved.solve = false;
    const FixedLagSmootherResult r = twice.update(graphOf(arrived), v, {{X(k), 1.0 * k}}, unsolved);
    EXPECT_EQ(r.optimizer.iterations, 0);
    EXPECT_TRUE(twice.values().at<Eigen::Vector2d>(X(k)).isApprox(v.at<Eigen::Vector2d>(X(k))));  // as given
    EXPECT_THROW(twice.marginals(), std::logic_error);
    const FixedLagSmootherResult solved = twice.update(FactorGraph(), Values(), {});
    EXPECT_TRUE(solved.marginalized_keys.empty());  // nothing new: nothing behind the lag
    ASSERT_TRUE(solved.optimizer.converged());
    ASSERT_EQ(once.values().keys(), twice.values().keys());
    for (Key key : once.values().keys())
      EXPECT_LT((once.calculateEstimate<Eigen::Vector2d>(key) - twice.calculateEstimate<Eigen::Vector2d>(key)).norm(), 1e-12);
    expectWindowEqualsBatch(twice, all);
  }
}

TEST(FixedLagSmoother, OptimizerParamsSetBetweenUpdatesAreThoseOfTheNextSolves) {
  // Gauss-Newton limited to 0 iterations leaves the given values; set to Levenberg-Marquardt
  // with the newest variable eliminated last, the next solve reaches the batch solution.
  FixedLagSmootherParams params = gaussNewtonParams(4);
  params.optimizer.max_iterations = 0;
  FixedLagSmoother smoother(params);
  LinearChain chain(24);
  std::vector<LinearMeasurement> all;
  for (int k = 0; k < 10; ++k) {
    const std::vector<LinearMeasurement> arrived = chain.step(k);
    all.insert(all.end(), arrived.begin(), arrived.end());
    Values v;
    v.insert(X(k), chain.initialGuess());
    if (k == 5) {
      OptimizerParams lm;
      lm.method = OptimizerParams::Method::kLevenbergMarquardt;
      lm.max_iterations = 50;
      lm.relative_cost_tolerance = 1e-15;
      lm.step_tolerance = 1e-13;
      lm.initial_lambda = 1e-9;
      lm.undamped_lambda = 1e-6;  // the estimator's: undamped steps while λ stays that small
      lm.ordering.groups[X(k)] = 1;
      smoother.setOptimizerParams(lm);
    }
    const FixedLagSmootherResult r = smoother.update(graphOf(arrived), v, {{X(k), 1.0 * k}});
    if (k < 5) {
      EXPECT_EQ(r.optimizer.iterations, 0);
      EXPECT_TRUE(smoother.values().at<Eigen::Vector2d>(X(k)).isApprox(v.at<Eigen::Vector2d>(X(k))));
    } else {
      EXPECT_GT(r.optimizer.iterations, 0);
      EXPECT_EQ(smoother.params().optimizer.method, OptimizerParams::Method::kLevenbergMarquardt);
    }
  }
  // From update 5 on the solves converge; the prior of the unsolved ones was linear anyway
  // (first-estimate Jacobians of a linear problem are exact), so the window is the batch's.
  expectWindowEqualsBatch(smoother, all);
}

TEST(FixedLagSmoother, ALongRunReusesTheEmptySlotsOfItsGraph) {
  // 300 updates of a window of 5: the graph's slots stay at the largest window's factor count
  // (marginalized factors, removed factors and priors leave slots that later factors take).
  FixedLagSmoother smoother(gaussNewtonParams(5));
  LinearChain chain(25);
  std::size_t most = 0;
  std::vector<FactorHandle> previous_one_row;
  for (int k = 0; k < 300; ++k) {
    Values v;
    v.insert(X(k), chain.initialGuess());
    FixedLagSmootherUpdateParams params;
    if (k % 7 == 3 && !previous_one_row.empty()) params.factors_to_remove = previous_one_row;  // now and then a removal
    const FixedLagSmootherResult r = smoother.update(graphOf(chain.step(k)), v, {{X(k), 1.0 * k}}, params);
    previous_one_row = {r.new_factor_handles[1]};
    most = std::max(most, smoother.graph().size() + r.marginalized_factors.size() + params.factors_to_remove.size());
    for (FactorHandle h : r.new_factor_handles) EXPECT_TRUE(smoother.graph().contains(h));
  }
  EXPECT_LE(smoother.graph().capacity(), most);
  EXPECT_LE(smoother.graph().capacity(), 20u);
}
