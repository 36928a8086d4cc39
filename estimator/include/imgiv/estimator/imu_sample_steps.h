#pragma once
// The I mode's sensor steps that start at an IMU sample inside an interval of the test window
// (ImuStepStarts::kSamples; docs/integrity.md, "Fault hypotheses"). A step
// δ = [δa; δω] of the sensor from sample m of the interval's pre-integration on moves the
// interval's increments (Δα, Δβ, δθ) by −Σ_{k ≥ m} S_k δ, S_k the influence of sample k
// (factors/imu_sample_influence.h), and every later interval of the window by its full step.
// Over the interval's basis of ImuStepStarts::kIntervalIncrements (its 9 increment rows, whitened, then
// the six axis steps over the later intervals) the step from sample m is the member
//   M_m = [−Σ_{k ≥ m} S_k ; I₆]   (9 + 6 rows, 6 columns; 9 rows for the newest interval),
// one per sample m ≥ 1 (m = 0 is the step from the keyframe), so one Gram of the 15 directions
// gives the slope of every start sample (integrity::memberSubspaceSlopes).
#include <vector>

#include "imgiv/factors/imu_factor.h"
#include "imgiv/integrity/fault_subspace.h"

namespace imgiv::estimator {

/// Unit vectors of the interval's pre-integrated Δα, Δβ, ΔR (its 9 measurement rows before the
/// bias rows, from row0), whitened with the factor's noise: with them any change of the
/// interval's increments, such as a sensor step that starts inside it.
void appendImuIntervalRows(const factors::ImuFactor& f, int row0, std::vector<integrity::FaultDirection>& basis);

/// The steps from every sample after the first of f's pre-integration, continued by
/// later_axis_steps (the accelerometer x, y, z and gyroscope x, y, z steps over the later
/// intervals of the test window, integrity_round.cpp's order; empty for the newest interval).
integrity::SubspaceUnion imuSampleStepUnion(const factors::ImuFactor& f, int row0,
                                            std::vector<integrity::FaultDirection> later_axis_steps);

}  // namespace imgiv::estimator
