#pragma once
// The keyframe each sensor factor of the estimator's window belongs to (GNSS: its epoch; IMU:
// the interval's end; vision: the observing keyframe), which the integrity step's test window
// is made of. Keyed by the factor object, so it does not depend on the graph's handles.
#include <cstdint>
#include <unordered_map>

#include "imgiv/core/factor.h"

namespace imgiv::estimator {

using FactorKeyframes = std::unordered_map<const Factor*, std::uint64_t>;

}  // namespace imgiv::estimator
