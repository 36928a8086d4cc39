#pragma once
// FixedLagSmoother: a sliding window over a factor graph, in the shape of GTSAM's
// BatchFixedLagSmoother. Each update() adds factors and variables, with a timestamp for the
// variables that leave by the lag, marginalizes the variables that have fallen behind the lag
// (and those the caller names), and solves the window with NonlinearOptimizer (Gauss-Newton or
// Levenberg-Marquardt, within an iteration and time budget).
//
// Order of an update: (1) the factors to remove leave the graph; (2) the new factors, values
// and timestamps enter; (3) the variables older than the lag, and those listed in
// FixedLagSmootherUpdateParams::marginalize_keys, are marginalized: marginalize()
// (schur_marginalization.h) over the factors touching them, linearized at the present values,
// those factors leave the graph, the variables leave Values and the timestamps, and the
// resulting LinearPriorFactor on their neighbours enters the graph; (4) every variable that no
// factor touches any more is dropped (not kept as an unconstrained variable, which would make
// H rank deficient); (5) the window is solved, unless the update says not to. Marginalizing
// before the solve (GTSAM's batch smoother does it after) keeps the last solve's linear system
// over exactly the variables of the window, which is what marginals() and an integrity layer
// read. A variable marginalized is linearized at its estimate of the previous update (or, if
// it is older than the lag on arrival, at the value it was given). Because the factors to
// remove leave first, a caller can drop factors of the variables that leave instead of
// marginalizing them (e.g. measurements it no longer trusts) in the update that marginalizes.
//
// Timestamps: a variable without one (as in GTSAM) is never behind the lag; it leaves when an
// update names it in marginalize_keys, or when no factor touches it any more. That is for
// variables whose lifetime is not their time: a calibration held for the whole run, or a
// correlated error state whose chain decides when it is forgotten.
//
// An update without new variables, timestamps or keys to marginalize marginalizes nothing: a
// caller's step between solves (remove some factors, add others in their place, solve again)
// is such an update. One with solve = false stops after (4): the caller can look at the window
// at its new values before it is solved (e.g. drop factors that cannot be evaluated there) and
// solve with the next update.
//
// The prior holds its own linearization point: LinearPriorFactor keeps a copy of the values of
// its variables at the marginalization (first-estimate Jacobians: its R is constant, and its
// error is r0 + R (x ⊖ x̄) for any later estimate x), so the prior's information never changes
// when the window's estimate moves.
//
// The lag: in seconds (a variable with timestamp t leaves when t < t_newest − lag_s, t_newest
// the largest timestamp in the window) or in keyframes (a variable leaves when its timestamp
// is older than the lag_keyframes newest distinct timestamps in the window).
//
// The optimizer, its linear system and its factorization are kept from one update to the next:
// the factors that did not move keep their linearizations (revision.h), and the symbolic
// analysis is reused whenever the window's block shape repeats (CholmodFactorization::prepare
// compares shapes, not keys), which a window sliding at a steady rate does after it is full.
// Its parameters can change between updates (setOptimizerParams: e.g. an elimination ordering
// that puts the newest variables last). The graph keeps the slots of removed factors empty, so
// every handle stays valid while its factor is in the graph, and fills them with later factors
// (FactorGraph::add), so a long run holds no more slots than its largest window.
#include <map>
#include <optional>
#include <vector>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/key.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/values.h"

namespace imgiv {

struct FixedLagSmootherParams {
  /// The lag: exactly one of the two is set. lag_s: seconds behind the newest timestamp
  /// (finite, ≥ 0). lag_keyframes: the number of newest distinct timestamps kept (≥ 1).
  std::optional<double> lag_s;
  std::optional<int> lag_keyframes;
  /// The solver of each update (method, iteration and time budget, ordering constraints).
  OptimizerParams optimizer;
  /// marginalize()'s eigenvalue tolerance: directions of the marginal information below it
  /// (relative to the largest eigenvalue) are dropped from the prior, not inverted.
  double marginalization_eigenvalue_tolerance = 1e-12;

  /// Throws std::invalid_argument, naming the field, unless exactly one lag is set and every
  /// value is in range.
  void validate() const;
};

/// What an update does besides adding factors, values and timestamps (GTSAM's
/// ISAM2UpdateParams' counterpart).
struct FixedLagSmootherUpdateParams {
  /// Handles of graph() whose factors leave, first of all (step 1 of the file comment).
  std::vector<FactorHandle> factors_to_remove;
  /// Variables marginalized in step 3 besides those behind the lag, with or without a
  /// timestamp; each in the window or new in this update.
  std::vector<Key> marginalize_keys;
  /// false: the window is updated (steps 1-4), not solved; marginals() is then unavailable
  /// until an update solves it.
  bool solve = true;
};

struct FixedLagSmootherResult {
  /// The solve of this update (iterations, termination, costs, seconds); default when the
  /// window was empty or the update did not solve.
  OptimizerResult optimizer;
  /// True when this update's solve reused the symbolic analysis of an earlier one.
  bool analysis_reused = false;
  /// Running counts over the smoother's life: symbolic analyses done, and solves that reused one.
  int analyses = 0;
  int analysis_reuses = 0;
  /// The variables marginalized into the prior this update, in key order, and the factors that
  /// left the graph with them (their information is in the prior now).
  std::vector<Key> marginalized_keys;
  std::vector<Factor::shared_ptr> marginalized_factors;
  /// The variables dropped because no factor touched them any more.
  std::vector<Key> dropped_keys;
  /// Directions of the marginal information dropped as uninformative this update.
  int dropped_directions = 0;
  /// The handles in graph() of the new factors, in the order of new_factors' handles (for
  /// factors_to_remove of a later update, e.g. a measurement excluded as faulty).
  std::vector<FactorHandle> new_factor_handles;
};

class FixedLagSmoother {
 public:
  using KeyTimestamps = std::map<Key, double>;

  /// Throws std::invalid_argument for invalid params (FixedLagSmootherParams::validate).
  explicit FixedLagSmoother(FixedLagSmootherParams params);

  /// Adds new_factors (its present factors) and new_values, sets the timestamps, removes
  /// params.factors_to_remove (handles of graph()), marginalizes and solves (see the file
  /// comment). key_timestamps may hold a timestamp for any new value (one without leaves only
  /// as the file comment says) and may update the timestamp of a variable already in the
  /// window. Throws std::invalid_argument, before changing anything, when a new value already
  /// exists, a timestamp is not finite or is of a variable neither new nor in the window, a
  /// handle to remove holds no factor (or is listed twice), a key to marginalize is neither new
  /// nor in the window, or a new factor references a variable that has no value. A
  /// RankDeficiencyError of the solve propagates, the window updated but not solved.
  FixedLagSmootherResult update(const FactorGraph& new_factors, const Values& new_values,
                                const KeyTimestamps& key_timestamps, const FixedLagSmootherUpdateParams& params);
  /// GTSAM's signature: update(new_factors, new_values, key_timestamps, {factors_to_remove}).
  FixedLagSmootherResult update(const FactorGraph& new_factors, const Values& new_values,
                                const KeyTimestamps& key_timestamps,
                                const std::vector<FactorHandle>& factors_to_remove = {}) {
    return update(new_factors, new_values, key_timestamps, FixedLagSmootherUpdateParams{factors_to_remove, {}, true});
  }

  /// The solver of the next updates' solves (method, budgets, damping, ordering constraints);
  /// the optimizer keeps its linearizations and symbolic analysis across the change.
  void setOptimizerParams(OptimizerParams params);

  /// The estimate of every variable in the window after the last update.
  const Values& calculateEstimate() const { return values_; }
  template <class T>
  const T& calculateEstimate(Key key) const {
    return values_.at<T>(key);
  }

  const FactorGraph& graph() const { return graph_; }
  const Values& values() const { return values_; }
  const KeyTimestamps& timestamps() const { return timestamps_; }
  const FixedLagSmootherParams& params() const { return params_; }

  /// Covariances, hat rows and leverages of the window at the last solve: a Marginals over the
  /// optimizer's linear system (linearized at the estimate) and its factorization, factorized
  /// undamped first when the solve ended on a damped one (the same values are not factorized
  /// twice), so no second build or symbolic analysis. Valid until the next update(). Throws
  /// std::logic_error when the window has not been solved since its last change.
  Marginals marginals();

 private:
  void checkInput(const FactorGraph& new_factors, const Values& new_values, const KeyTimestamps& key_timestamps,
                  const FixedLagSmootherUpdateParams& params) const;
  /// The variables behind the lag and those named, in key order.
  std::vector<Key> keysToMarginalize(const std::vector<Key>& named) const;
  void marginalizeKeys(const std::vector<Key>& keys, FixedLagSmootherResult& result);
  /// Drops the candidates still in the window that no factor touches, in key order.
  void dropUntouchedKeys(std::vector<Key> candidates, FixedLagSmootherResult& result);

  FixedLagSmootherParams params_;
  FactorGraph graph_;
  Values values_;
  KeyTimestamps timestamps_;
  NonlinearOptimizer optimizer_;
  bool solved_ = false;  // the optimizer's system is of the present window
  int analysis_reuses_ = 0;
};

}  // namespace imgiv
