#include "imgiv/estimator/window_update.h"

#include <utility>

#include "imgiv/core/schur_marginalization.h"

namespace imgiv::estimator {

void WindowUpdate::add(Factor::shared_ptr factor, std::optional<std::uint64_t> k) {
  if (k) keyframe_of_[factor.get()] = *k;
  new_factors_.add(std::move(factor));
}

void WindowUpdate::remove(FactorHandle handle) {
  if (!to_remove_.insert(handle).second) return;
  keyframe_of_.erase(smoother_.graph().at(handle).get());
}

void WindowUpdate::removeTouching(const std::vector<Key>& keys) {
  for (FactorHandle h : factorsTouching(smoother_.graph(), keys)) remove(h);
  for (FactorHandle h : factorsTouching(new_factors_, keys)) {
    keyframe_of_.erase(new_factors_.at(h).get());
    new_factors_.remove(h);
  }
  for (Key key : keys) {
    if (!new_values_.exists(key)) continue;
    new_values_.erase(key);
    timestamps_.erase(key);
  }
}

FixedLagSmootherResult WindowUpdate::apply(bool solve) {
  // Taken out first: the update is spent whether or not the smoother throws.
  FixedLagSmootherUpdateParams params;
  params.factors_to_remove.assign(to_remove_.begin(), to_remove_.end());
  params.marginalize_keys = std::exchange(marginalize_, {});
  params.solve = solve;
  to_remove_.clear();
  const FactorGraph factors = std::exchange(new_factors_, FactorGraph());
  const Values values = std::exchange(new_values_, Values());
  const FixedLagSmoother::KeyTimestamps timestamps = std::exchange(timestamps_, {});
  FixedLagSmootherResult result = smoother_.update(factors, values, timestamps, params);
  for (const Factor::shared_ptr& f : result.marginalized_factors) keyframe_of_.erase(f.get());
  return result;
}

}  // namespace imgiv::estimator
