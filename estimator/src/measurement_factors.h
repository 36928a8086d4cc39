#pragma once
// Which of the window's factors are sensor measurements (internal to the estimator): the
// integrity step's GNSS rows and fault candidates, and the measurements kept out of the
// marginalization prior while their block's test fails.
#include "imgiv/core/factor.h"
#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/pseudorange_factor.h"

namespace imgiv::estimator {

/// The pseudorange of a plain or correlated-error pseudorange factor; nullptr for any other.
inline const factors::PseudorangeFactor* asPseudorange(const Factor* f) {
  if (auto* p = dynamic_cast<const factors::PseudorangeFactor*>(f)) return p;
  if (auto* c = dynamic_cast<const factors::CorrelatedPseudorangeFactor*>(f)) return &c->pseudorange();
  return nullptr;
}

/// A pseudorange or Doppler (not an error-state process factor of the GNSS block).
inline bool isGnssMeasurement(const Factor* f) {
  return asPseudorange(f) != nullptr || dynamic_cast<const factors::DopplerFactor*>(f) != nullptr;
}

/// A sensor's measurement: IMU pre-integration, reprojection, pseudorange or Doppler (not a
/// prior, process, clock model or excluded factor).
inline bool isSensorMeasurement(const Factor* f) {
  return dynamic_cast<const factors::ImuFactor*>(f) != nullptr ||
         dynamic_cast<const factors::InverseDepthFactor*>(f) != nullptr ||
         dynamic_cast<const factors::InverseDepthAnchorFactor*>(f) != nullptr || isGnssMeasurement(f);
}

}  // namespace imgiv::estimator
