#pragma once
// Gauss-Newton and Levenberg-Marquardt over a FactorGraph, on SparseLinearSystem and
// CholmodFactorization (the symbolic analysis is done once per structure and reused).
//
// Levenberg-Marquardt damping (Marquardt's scaling with Nielsen's update, as Ceres):
// solve (H + λ D) δ = −g with D = diag(H) clamped to [min_diagonal, max_diagonal];
// the gain ratio ρ = (F(x) − F(x ⊕ δ)) / (L(0) − L(δ)), L the quadratic model; a step with
// ρ > min_relative_decrease is taken and λ ← λ · max(1/3, 1 − (2ρ − 1)³), ν ← 2; otherwise
// λ ← λ ν, ν ← 2ν and the step is retried. Before the first iteration the undamped H is
// factorized once, so a rank-deficient problem is reported (RankDeficiencyError naming the
// variables) instead of being silently regularized by the damping.
#include <limits>
#include <memory>
#include <string>

#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/factor_graph.h"
#include "imgiv/core/ordering_constraints.h"
#include "imgiv/core/values.h"

namespace imgiv {

struct OptimizerParams {
  enum class Method { kGaussNewton, kLevenbergMarquardt };
  Method method = Method::kLevenbergMarquardt;
  int max_iterations = 50;
  /// Stop when (F_old − F_new) / F_old falls below this.
  double relative_cost_tolerance = 1e-10;
  /// Stop when the tangent step's norm |δ| falls below this.
  double step_tolerance = 1e-10;
  /// Wall-clock budget in seconds for the whole optimization.
  double time_budget_s = std::numeric_limits<double>::infinity();
  double initial_lambda = 1e-4;
  double min_diagonal = 1e-6;
  double max_diagonal = 1e32;
  double min_relative_decrease = 1e-3;
  double max_lambda = 1e16;
  /// LM: while λ ≤ undamped_lambda the step is the undamped Gauss-Newton one (H factorized as
  /// it is, λ taken as 0 in the model's decrease); a rejected undamped step raises λ above the
  /// threshold. For a warm-started window whose λ stays tiny this drops the damping's relative
  /// λ change of the step and, more to the point, a numeric factorization per solve: the first
  /// step reuses the undamped factorization of the rank check, and a solve that stops on the
  /// model's decrease leaves the undamped factorization at the solution that Marginals need
  /// (CholmodFactorization does not factorize the same values twice). 0: always damped.
  double undamped_lambda = 0.0;
  /// GN: stop (diverged) when the cost grows past this factor of the initial cost.
  double divergence_factor = 1e6;
  OrderingConstraints ordering;
};

struct OptimizerResult {
  enum class Termination {
    kCostConverged,
    kStepConverged,
    kMaxIterations,
    kTimeBudget,
    kDiverged,
    kLambdaTooLarge,
  };
  Termination termination = Termination::kMaxIterations;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double final_lambda = 0.0;
  double seconds = 0.0;
  int analyses = 0;  // symbolic analyses done
  bool converged() const {
    return termination == Termination::kCostConverged || termination == Termination::kStepConverged;
  }
};

std::string toString(OptimizerResult::Termination termination);

class NonlinearOptimizer {
 public:
  explicit NonlinearOptimizer(OptimizerParams params = {}) : params_(std::move(params)) {}

  /// Minimizes graph's cost starting from (and updating) values.
  OptimizerResult optimize(const FactorGraph& graph, Values& values);

  /// The factorization of the last call (of the undamped H at the final values when the
  /// method is Gauss-Newton and it converged; re-factorize for Marginals otherwise).
  CholmodFactorization& factorization() { return factorization_; }
  /// The selected inverse of factorization(), kept with it so that its plan carries over from
  /// one solve's Marginals to the next (Marginals(system(), selectedInverse())).
  SelectedInverse& selectedInverse() { return selected_inverse_; }
  /// The linear system of the last call, linearized at the values it returned (null before
  /// the first call). With factorization() re-factorized undamped it gives Marginals without
  /// a second build and symbolic analysis.
  const SparseLinearSystem* system() const { return system_.get(); }
  const OptimizerParams& params() const { return params_; }
  /// New parameters for the next calls; the linearization storage of the last call's system is
  /// kept for them (a caller that optimizes a sliding window keeps one optimizer).
  void setParams(OptimizerParams params) { params_ = std::move(params); }

 private:
  OptimizerParams params_;
  CholmodFactorization factorization_;
  SelectedInverse selected_inverse_{factorization_};
  std::unique_ptr<SparseLinearSystem> system_;
};

/// x ⊕ δ for every key of the system, δ in its column order.
void retractSystem(const SparseLinearSystem& system, const Eigen::VectorXd& delta, Values& values);

}  // namespace imgiv
