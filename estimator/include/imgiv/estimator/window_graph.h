#pragma once
// The estimator's window as its sensor builders see it: the factor graph, its values, and the
// keyframe each sensor factor belongs to (GNSS: its epoch; IMU: the interval's end; vision: the
// observing keyframe), which the integrity step's test window is made of.
#include <cstdint>
#include <unordered_map>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/values.h"

namespace imgiv::estimator {

using FactorKeyframes = std::unordered_map<const Factor*, std::uint64_t>;

struct WindowGraph {
  FactorGraph& graph;
  Values& values;
  FactorKeyframes& keyframe_of;

  /// Adds a sensor factor of keyframe k.
  FactorHandle add(Factor::shared_ptr factor, std::uint64_t k) {
    keyframe_of[factor.get()] = k;
    return graph.add(std::move(factor));
  }
  /// Removes a factor (and its keyframe entry).
  void remove(FactorHandle handle) {
    keyframe_of.erase(graph.at(handle).get());
    graph.remove(handle);
  }
};

}  // namespace imgiv::estimator
