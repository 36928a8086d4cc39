#pragma once
// The estimator's own window, recorded: estimator::Estimator run over the sports-field stream
// (estimator_stream.h: seed 1, no fault, camera on, the GNSS error states on, integrity off),
// stopped at its `steady_keyframe`-th keyframe after the first marginalization, and its graph
// and estimate copied into a ReferenceWindow, so that the benchmarks solve it as they solve the
// reference window. It holds what the estimator's keyframe solve holds: ImuFactors, inverse-depth
// factors with the anchor bearing estimated and their anchor factors, pseudoranges with their
// multipath / ionosphere / troposphere states, Dopplers, the Gauss-Markov links and stationary
// priors of the error states, clock factors, the yaw prior and the marginalization prior.
// Initial values: the estimator's estimate with the keyframes' states perturbed (seeded) as
// the reference window perturbs its truth, so that Gauss-Newton needs iterations; the
// landmarks and error states start at the estimate.
#include <cstdint>

#include "reference_window.h"

namespace imgiv::bench {

struct EstimatorWindowSpec {
  double duration_s = 60.0;  // of the simulated stream (enough for steady_keyframe)
  int steady_keyframe = 40;  // as the estimator benchmark's diagnostics
  std::uint64_t seed = 1;    // of the perturbation
};

/// Throws std::runtime_error when the stream ends before the keyframe.
ReferenceWindow recordEstimatorWindow(const EstimatorWindowSpec& spec = {});

}  // namespace imgiv::bench
