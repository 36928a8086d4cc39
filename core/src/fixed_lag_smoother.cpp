#include "imgiv/core/fixed_lag_smoother.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "imgiv/core/schur_marginalization.h"

namespace imgiv {

void FixedLagSmootherParams::validate() const {
  if (lag_s.has_value() == lag_keyframes.has_value())
    throw std::invalid_argument(
        "FixedLagSmootherParams: set exactly one of lag_s (seconds) and lag_keyframes (distinct timestamps)");
  if (lag_s && !(std::isfinite(*lag_s) && *lag_s >= 0.0))
    throw std::invalid_argument("FixedLagSmootherParams: lag_s must be finite and ≥ 0, got " + std::to_string(*lag_s));
  if (lag_keyframes && *lag_keyframes < 1)
    throw std::invalid_argument("FixedLagSmootherParams: lag_keyframes must be ≥ 1, got " +
                                std::to_string(*lag_keyframes));
  if (!(marginalization_eigenvalue_tolerance >= 0.0))
    throw std::invalid_argument("FixedLagSmootherParams: marginalization_eigenvalue_tolerance must be ≥ 0");
}

FixedLagSmoother::FixedLagSmoother(FixedLagSmootherParams params)
    : params_((params.validate(), std::move(params))), optimizer_(params_.optimizer) {}

void FixedLagSmoother::checkInput(const FactorGraph& new_factors, const Values& new_values,
                                  const KeyTimestamps& key_timestamps,
                                  const FixedLagSmootherUpdateParams& params) const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("FixedLagSmoother::update: " + what); };
  for (Key k : new_values.keys())
    if (values_.exists(k)) fail("the new value " + keyToString(k) + " is already in the window");
  for (const auto& [k, t] : key_timestamps) {
    if (!values_.exists(k) && !new_values.exists(k))
      fail("a timestamp is given for " + keyToString(k) + ", which is neither a new value nor in the window");
    if (!std::isfinite(t)) fail("the timestamp of " + keyToString(k) + " is not finite");
  }
  for (Key k : params.marginalize_keys)
    if (!values_.exists(k) && !new_values.exists(k))
      fail("the key to marginalize " + keyToString(k) + " is neither a new value nor in the window");
  std::set<FactorHandle> removed;
  for (FactorHandle h : params.factors_to_remove) {
    if (!graph_.contains(h)) fail("factor handle " + std::to_string(h) + " to remove holds no factor");
    if (!removed.insert(h).second) fail("factor handle " + std::to_string(h) + " is listed twice to remove");
  }
  for (const auto& f : new_factors.slots()) {
    if (!f) continue;
    for (Key k : f->keys())
      if (!values_.exists(k) && !new_values.exists(k))
        fail("a new factor references " + keyToString(k) + ", which has no value");
  }
}

FixedLagSmootherResult FixedLagSmoother::update(const FactorGraph& new_factors, const Values& new_values,
                                                const KeyTimestamps& key_timestamps,
                                                const FixedLagSmootherUpdateParams& params) {
  checkInput(new_factors, new_values, key_timestamps, params);
  FixedLagSmootherResult result;
  solved_ = false;
  // The variables that may have no factor after this update: those of the factors that leave
  // and the new ones (every other variable of the window keeps the factors it had).
  std::vector<Key> candidates = new_values.keys();
  for (FactorHandle h : params.factors_to_remove) {
    const std::vector<Key>& keys = graph_.at(h)->keys();
    candidates.insert(candidates.end(), keys.begin(), keys.end());
    graph_.remove(h);
  }
  values_.insert(new_values);
  for (const auto& [k, t] : key_timestamps) timestamps_[k] = t;
  for (const auto& f : new_factors.slots())
    if (f) result.new_factor_handles.push_back(graph_.add(f));

  marginalizeKeys(keysToMarginalize(params.marginalize_keys), result);
  for (const Factor::shared_ptr& f : result.marginalized_factors)
    candidates.insert(candidates.end(), f->keys().begin(), f->keys().end());
  dropUntouchedKeys(std::move(candidates), result);

  if (params.solve && graph_.size() > 0) {
    result.optimizer = optimizer_.optimize(graph_, values_);
    solved_ = true;
    result.analysis_reused = result.optimizer.analyses == 0;
    analysis_reuses_ += result.analysis_reused ? 1 : 0;
  }
  result.analyses = optimizer_.factorization().analysisCount();
  result.analysis_reuses = analysis_reuses_;
  return result;
}

void FixedLagSmoother::setOptimizerParams(OptimizerParams params) {
  params_.optimizer = std::move(params);
  optimizer_.setParams(params_.optimizer);
}

std::vector<Key> FixedLagSmoother::keysToMarginalize(const std::vector<Key>& named) const {
  std::set<Key> keys(named.begin(), named.end());
  auto sorted = [&keys] { return std::vector<Key>(keys.begin(), keys.end()); };
  if (timestamps_.empty()) return sorted();
  double oldest_kept;
  if (params_.lag_s) {
    double newest = timestamps_.begin()->second;
    for (const auto& entry : timestamps_) newest = std::max(newest, entry.second);
    oldest_kept = newest - *params_.lag_s;
  } else {
    std::set<double> distinct;
    for (const auto& entry : timestamps_) distinct.insert(entry.second);
    const auto keep = static_cast<std::size_t>(*params_.lag_keyframes);
    if (distinct.size() <= keep) return sorted();
    oldest_kept = *std::prev(distinct.end(), static_cast<std::ptrdiff_t>(keep));
  }
  for (const auto& [k, t] : timestamps_)
    if (t < oldest_kept) keys.insert(k);
  return sorted();
}

void FixedLagSmoother::marginalizeKeys(const std::vector<Key>& keys, FixedLagSmootherResult& result) {
  if (keys.empty()) return;
  const std::vector<FactorHandle> handles = factorsTouching(graph_, keys);
  if (!handles.empty()) {
    MarginalizationResult marginal =
        marginalize(graph_, values_, handles, keys, params_.marginalization_eigenvalue_tolerance);
    result.marginalized_factors.reserve(handles.size());
    for (FactorHandle h : handles) {
      result.marginalized_factors.push_back(graph_.at(h));
      graph_.remove(h);
    }
    if (marginal.prior) graph_.add(marginal.prior);
    result.dropped_directions = marginal.dropped_directions;
  }
  for (Key k : keys) {
    values_.erase(k);
    timestamps_.erase(k);
  }
  result.marginalized_keys = keys;
}

void FixedLagSmoother::dropUntouchedKeys(std::vector<Key> candidates, FixedLagSmootherResult& result) {
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::erase_if(candidates, [this](Key k) { return !values_.exists(k); });  // marginalized
  if (candidates.empty()) return;
  // One pass over the graph, marking the candidates a factor touches (a set of every key of
  // the graph cost 0.1 ms a call on the estimator's window).
  std::vector<char> touched(candidates.size(), 0);
  for (const auto& f : graph_.slots()) {
    if (!f) continue;
    for (Key k : f->keys()) {
      const auto it = std::lower_bound(candidates.begin(), candidates.end(), k);
      if (it != candidates.end() && *it == k) touched[static_cast<std::size_t>(it - candidates.begin())] = 1;
    }
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (touched[i]) continue;
    values_.erase(candidates[i]);
    timestamps_.erase(candidates[i]);
    result.dropped_keys.push_back(candidates[i]);
  }
}

Marginals FixedLagSmoother::marginals() {
  if (!solved_ || optimizer_.system() == nullptr)
    throw std::logic_error("FixedLagSmoother::marginals: no solve of the present window (call update() first)");
  // The last LM step may have been factorized damped; the covariance is of the undamped H at
  // the estimate (a no-op when that is the factor already held).
  optimizer_.factorization().factorize(*optimizer_.system());
  return Marginals(*optimizer_.system(), optimizer_.selectedInverse());
}

}  // namespace imgiv
