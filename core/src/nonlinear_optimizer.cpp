#include "imgiv/core/nonlinear_optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "imgiv/core/sparse_linear_system.h"

namespace imgiv {

std::string toString(OptimizerResult::Termination termination) {
  using T = OptimizerResult::Termination;
  switch (termination) {
    case T::kCostConverged: return "cost converged";
    case T::kStepConverged: return "step converged";
    case T::kMaxIterations: return "maximum iterations";
    case T::kTimeBudget: return "time budget";
    case T::kDiverged: return "diverged";
    case T::kLambdaTooLarge: return "damping too large";
  }
  return "unknown";
}

void retractSystem(const SparseLinearSystem& system, const Eigen::VectorXd& delta, Values& values) {
  for (int b = 0; b < system.numBlocks(); ++b)
    values.retractInPlace(system.keys()[b], delta.data() + system.blockOffset(b));
}

namespace {
// The cost of the trial point the system was just linearized at, over the factors that could
// be evaluated at the previous linearization point (invalid_before, in factorHandles() order):
// a factor that cannot be evaluated there is in neither the model's cost nor H, so counting it
// would compare unlike sums, while +∞ for a factor that fails only at the trial (a landmark
// pushed behind the camera) rejects the step. (Counting a factor that is invalid everywhere as
// ∞ at every trial made LM reject every step, grow λ until the step vanished, and stop as
// "step converged" far from the minimum.) Summed in the order linearize() sums the cost: with
// the same factors valid, the same number as Σ Factor::error(trial).
double trialCost(const SparseLinearSystem& system, const std::vector<FactorHandle>& invalid_before) {
  const std::vector<FactorHandle>& invalid_now = system.invalidFactors();
  if (!std::includes(invalid_before.begin(), invalid_before.end(), invalid_now.begin(), invalid_now.end()))
    return std::numeric_limits<double>::infinity();
  if (invalid_before.size() == invalid_now.size()) return system.cost();
  double total = 0.0;
  std::size_t next_invalid = 0;
  const std::vector<FactorHandle>& handles = system.factorHandles();
  for (std::size_t i = 0; i < handles.size(); ++i) {
    if (next_invalid < invalid_before.size() && invalid_before[next_invalid] == handles[i]) {
      ++next_invalid;
      continue;
    }
    total += system.linearizedFactor(static_cast<int>(i)).cost;
  }
  return total;
}
}  // namespace

OptimizerResult NonlinearOptimizer::optimize(const FactorGraph& graph, Values& values) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const int analyses_before = factorization_.analysisCount();

  OptimizerResult result;
  {
    // The last call's Jacobian storage for the factors still in the graph (no allocation per
    // factor and call in a sliding window; 7 % of the estimator's keyframe).
    auto system = std::make_unique<SparseLinearSystem>(graph, values);
    if (system_) system->reuseStorageOf(*system_);
    system_ = std::move(system);
  }
  SparseLinearSystem& system = *system_;
  factorization_.prepare(system, params_.ordering);
  system.linearize(values);
  double cost = system.cost();
  result.initial_cost = result.final_cost = cost;

  const bool lm = params_.method == OptimizerParams::Method::kLevenbergMarquardt;
  double lambda = params_.initial_lambda, nu = 2.0;
  std::vector<double> damped;
  Eigen::VectorXd delta(system.dimension());
  Values trial;
  std::vector<FactorHandle> invalid_before;

  if (lm) factorization_.factorize(system);  // reports rank deficiency before damping hides it

  for (int iter = 0; iter < params_.max_iterations; ++iter) {
    if (elapsed() > params_.time_budget_s) {
      result.termination = OptimizerResult::Termination::kTimeBudget;
      break;
    }
    result.iterations = iter + 1;
    if (!lm) {
      factorization_.factorize(system);
      delta = -system.gradient();
      factorization_.solveInPlace(delta);
      retractSystem(system, delta, values);
      system.linearize(values);
      const double new_cost = system.cost();
      const double decrease = cost - new_cost;
      cost = new_cost;
      if (!std::isfinite(cost) || cost > params_.divergence_factor * std::max(result.initial_cost, 1e-300)) {
        result.termination = OptimizerResult::Termination::kDiverged;
        break;
      }
      if (delta.norm() <= params_.step_tolerance) {
        result.termination = OptimizerResult::Termination::kStepConverged;
        break;
      }
      if (decrease >= 0.0 && decrease <= params_.relative_cost_tolerance * std::max(cost + decrease, 1e-300)) {
        result.termination = OptimizerResult::Termination::kCostConverged;
        break;
      }
      continue;
    }

    // Levenberg-Marquardt: retry with growing λ until the step decreases the cost.
    bool accepted = false, stop = false;
    while (!accepted) {
      const bool undamped = lambda <= params_.undamped_lambda;
      const double lam = undamped ? 0.0 : lambda;
      if (undamped) {
        factorization_.factorize(system);  // the rank check's factorization when nothing moved
      } else {
        damped = system.hessianValues();
        for (int j = 0; j < system.dimension(); ++j) {
          const int p = system.diagonalPositions()[j];
          damped[p] += lambda * std::clamp(system.hessianValues()[p], params_.min_diagonal, params_.max_diagonal);
        }
        factorization_.factorize(system, damped);
      }
      delta = -system.gradient();
      factorization_.solveInPlace(delta);
      // L(0) − L(δ) = −gᵀδ − ½ δᵀHδ, with Hδ = −g − λDδ: = ½ (−gᵀδ + λ δᵀDδ).
      double dDd = 0.0;
      for (int j = 0; j < system.dimension(); ++j) {
        const int p = system.diagonalPositions()[j];
        dDd += delta[j] * delta[j] *
               std::clamp(system.hessianValues()[p], params_.min_diagonal, params_.max_diagonal);
      }
      const double predicted = 0.5 * (-system.gradient().dot(delta) + lam * dDd);
      // At the minimum the model promises less than the tolerance: the measured change is
      // rounding noise, and rejecting it only grows λ until the time budget runs out (as
      // Ceres' function tolerance, the test is on the model's decrease too). Only while the
      // damping is light (λ ≤ kLightDamping), where the damped model's decrease is close to
      // the Gauss-Newton one: a heavily damped step promises little far from the minimum too.
      constexpr double kLightDamping = 1e-3;
      if (lambda <= kLightDamping && predicted >= 0.0 &&
          predicted <= params_.relative_cost_tolerance * std::max(cost, 1e-300)) {
        result.termination = OptimizerResult::Termination::kCostConverged;
        stop = true;
        break;
      }
      trial = values;
      retractSystem(system, delta, trial);
      // The trial point is linearized at once and its cost read from the system: an accepted
      // step (the rule on a warm-started window) then needs no second pass over the factors;
      // a rejected one linearizes at values again.
      invalid_before.assign(system.invalidFactors().begin(), system.invalidFactors().end());
      system.linearize(trial);
      const double new_cost = trialCost(system, invalid_before);
      const double rho = predicted > 0.0 ? (cost - new_cost) / predicted : -1.0;
      if (std::isfinite(new_cost) && rho > params_.min_relative_decrease) {
        accepted = true;
        std::swap(values, trial);  // trial keeps the variables, reused by the next assignment
        const double decrease = cost - new_cost;
        // The next step's baseline is the cost of every factor evaluable here: a factor that
        // became evaluable at this point is in the system, its H and its model, from now on.
        cost = system.cost();
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        nu = 2.0;
        if (delta.norm() <= params_.step_tolerance) {
          result.termination = OptimizerResult::Termination::kStepConverged;
          stop = true;
        } else if (decrease <= params_.relative_cost_tolerance * std::max(cost + decrease, 1e-300)) {
          result.termination = OptimizerResult::Termination::kCostConverged;
          stop = true;
        }
      } else {
        system.linearize(values);  // back to the point the next damped step starts from
        if (delta.norm() <= params_.step_tolerance) {
          result.termination = OptimizerResult::Termination::kStepConverged;
          stop = true;
          break;
        }
        lambda *= nu;
        if (undamped) lambda = std::max(lambda, nu * params_.undamped_lambda);
        nu *= 2.0;
        if (lambda > params_.max_lambda) {
          result.termination = OptimizerResult::Termination::kLambdaTooLarge;
          stop = true;
          break;
        }
        if (elapsed() > params_.time_budget_s) {
          result.termination = OptimizerResult::Termination::kTimeBudget;
          stop = true;
          break;
        }
      }
    }
    if (stop) break;
  }
  result.final_cost = cost;
  result.final_lambda = lm ? lambda : 0.0;
  result.seconds = elapsed();
  result.analyses = factorization_.analysisCount() - analyses_before;
  return result;
}

}  // namespace imgiv
