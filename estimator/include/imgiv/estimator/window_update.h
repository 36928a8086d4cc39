#pragma once
// The estimator's window as its sensor builders see it: the smoother's window
// (core/fixed_lag_smoother.h), read only, and the next update being built over it (new
// factors, values and timestamps, factors to remove, variables to marginalize), with the
// keyframe each sensor factor belongs to (window_graph.h). apply() hands the update to the
// smoother and starts an empty one.
#include <cstdint>
#include <optional>
#include <set>
#include <vector>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/fixed_lag_smoother.h"
#include "imgiv/core/values.h"
#include "imgiv/estimator/window_graph.h"

namespace imgiv::estimator {

class WindowUpdate {
 public:
  WindowUpdate(FixedLagSmoother& smoother, FactorKeyframes& keyframe_of)
      : smoother_(smoother), keyframe_of_(keyframe_of) {}

  /// The window as of the last update (not including this one).
  const FixedLagSmoother& window() const { return smoother_; }
  /// A variable's value: new in this update, else the window's.
  template <class T>
  const T& at(Key key) const {
    return new_values_.exists(key) ? new_values_.at<T>(key) : smoother_.values().at<T>(key);
  }
  /// A new variable. With a timestamp it leaves by the smoother's lag; without one when
  /// marginalize() names it or when no factor touches it any more.
  template <class T>
  void insert(Key key, const T& value, std::optional<double> timestamp = std::nullopt) {
    new_values_.insert(key, value);
    if (timestamp) timestamps_[key] = *timestamp;
  }
  /// New variables without timestamps (Values::insert(Values)).
  void insert(const Values& values) { new_values_.insert(values); }
  /// A new factor; a sensor factor of keyframe k when k is given.
  void add(Factor::shared_ptr factor, std::optional<std::uint64_t> k = std::nullopt);
  /// Removes a factor of the window (listed once however often it is named).
  void remove(FactorHandle handle);
  /// Removes every factor, of the window or new, that touches one of keys, and the new values
  /// of keys (those of the window leave with their last factor).
  void removeTouching(const std::vector<Key>& keys);
  /// Whether the window's factor at handle is already to be removed.
  bool removing(FactorHandle handle) const { return to_remove_.count(handle) > 0; }
  /// Marginalizes a variable of the window in this update, whatever its timestamp.
  void marginalize(Key key) { marginalize_.push_back(key); }

  /// Runs the update on the smoother (solve: FixedLagSmootherUpdateParams::solve), forgets
  /// the keyframes of the factors that left it, and starts an empty update.
  FixedLagSmootherResult apply(bool solve);

 private:
  FixedLagSmoother& smoother_;
  FactorKeyframes& keyframe_of_;
  FactorGraph new_factors_;
  Values new_values_;
  FixedLagSmoother::KeyTimestamps timestamps_;
  std::set<FactorHandle> to_remove_;
  std::vector<Key> marginalize_;
};

}  // namespace imgiv::estimator
