#include "estimator_window.h"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "estimator_stream.h"
#include "imgiv/core/key.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/prior_factor.h"
#include "imgiv/factors/pseudorange_factor.h"

namespace imgiv::bench {

using namespace imgiv::symbol_shorthand;

namespace {

// The estimator at its steady keyframe number `n` (1-based, after the first marginalization).
void runToSteadyKeyframe(const Stream& s, int n, estimator::Estimator& est) {
  std::size_t imu_i = 0, frame_i = 0;
  int steady_keyframes = 0;
  for (const GnssInput& g : s.gnss) {
    for (; imu_i < g.imu_end; ++imu_i) est.addImu(s.imu[imu_i]);
    for (; frame_i < g.frame_end; ++frame_i) est.addFeatures(s.frames[frame_i].first, s.frames[frame_i].second);
    const bool steady = est.initialized() && est.marginalizations() > 0;
    const std::optional<estimator::EpochResult> r = est.addGnss(g.t, g.meas);
    if (steady && r && r->keyframe && ++steady_keyframes == n) return;
  }
  throw std::runtime_error("recordEstimatorWindow: the stream ended before steady keyframe " + std::to_string(n));
}

VariableKind kindOf(Key k, int dim) {
  if (symbolChr(k) == 'q') return VariableKind::kRot3;
  switch (dim) {
    case 1: return VariableKind::kVector1;
    case 3: return VariableKind::kVector3;
    case 4: return VariableKind::kVector4;
    case 6: return VariableKind::kVector6;
    default: throw std::runtime_error("recordEstimatorWindow: " + keyToString(k) + " has no VariableKind");
  }
}

void countFactor(const Factor& f, ReferenceWindow& w) {
  if (dynamic_cast<const factors::ImuFactor*>(&f)) ++w.imu_factors;
  else if (dynamic_cast<const factors::InverseDepthFactor*>(&f)) ++w.vision_factors;
  else if (dynamic_cast<const factors::InverseDepthAnchorFactor*>(&f)) ++w.anchor_factors;
  else if (dynamic_cast<const factors::CorrelatedPseudorangeFactor*>(&f)) ++w.pseudorange_factors, ++w.correlated_factors;
  else if (dynamic_cast<const factors::PseudorangeFactor*>(&f)) ++w.pseudorange_factors;
  else if (dynamic_cast<const factors::DopplerFactor*>(&f)) ++w.doppler_factors;
  else if (dynamic_cast<const factors::GaussMarkovFactor*>(&f) || dynamic_cast<const factors::StationaryPriorFactor*>(&f))
    ++w.error_state_factors;
  else if (dynamic_cast<const factors::ClockBiasFactor*>(&f) || dynamic_cast<const factors::ClockDriftFactor*>(&f))
    ++w.clock_factors;
  else if (dynamic_cast<const LinearPriorFactor*>(&f)) ++w.marginal_prior_factors;
  else ++w.prior_factors;
}

}  // namespace

ReferenceWindow recordEstimatorWindow(const EstimatorWindowSpec& spec) {
  const Stream stream = makeStream(spec.duration_s);
  estimator::EstimatorOptions eo = stream.options;
  eo.integrity.enabled = false;
  eo.gnss_error_states = true;
  estimator::Estimator est(eo);
  runToSteadyKeyframe(stream, spec.steady_keyframe, est);

  ReferenceWindow w;
  w.T_bc = eo.camera.T_imu_cam;
  for (FactorHandle h : est.graph().handles()) {
    countFactor(*est.graph().at(h), w);
    w.graph.add(est.graph().at(h));
  }
  const std::set<Key> keys = w.graph.keys();
  w.truth = est.values().subset(std::vector<Key>(keys.begin(), keys.end()));  // the estimate
  std::vector<std::uint64_t> keyframes;
  for (Key k : keys) {
    w.kinds[k] = kindOf(k, est.values().dim(k));
    const char c = symbolChr(k);
    if (c == 'l') w.landmarks.push_back(k);
    if (c == 'p') keyframes.push_back(symbolIndex(k));
    if (std::string("mza").find(c) != std::string::npos) w.error_state_unknowns += est.values().dim(k);
  }
  std::sort(keyframes.begin(), keyframes.end());
  w.spec.keyframes = static_cast<int>(keyframes.size());
  const std::uint64_t newest = keyframes.back(), oldest = keyframes.front();
  w.newest_position = P(newest);
  for (Key k : w.graph.keys()) {
    if (symbolChr(k) == 'l') w.ordering.groups[k] = 0;
    else w.ordering.groups[k] = 1;
  }
  // The estimator's ordering: the newest keyframe's P Q V and the yaw last (its optimizerParams).
  for (Key k : {P(newest), Q(newest), V(newest), Y(0)}) w.ordering.groups[k] = 2;
  for (Key k : {P(newest), Q(newest), V(newest), B(newest), C(newest), D(newest)}) w.newest.push_back(k);
  for (Key k : {P(oldest), Q(oldest), V(oldest), B(oldest), C(oldest), D(oldest)}) w.oldest.push_back(k);
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  w.initial = w.truth;
  perturbKeyframeStates(keyframes, w.truth, rng, normal, w.initial);
  return w;
}

}  // namespace imgiv::bench
