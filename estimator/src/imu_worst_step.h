#pragma once
// The I mode's worst IMU steps of a round (IntegrityReport::imu_worst, imu_worst_window) from
// the monitor's worst directions of the IMU block (integrity::WorstFault): the coefficients of
// the six single-axis steps of a subspace (accelerometer x, y, z in m/s², gyroscope x, y, z in
// rad/s: the basis of integrity_round.cpp's appendImuSteps is the unit step of each axis) and
// the keyframe that subspace starts at.
#include <cstdint>

#include "imgiv/estimator/integrity_options.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "integrity_round.h"

namespace imgiv::estimator {

/// Into rep: the worst over every start at a keyframe (WindowRows::imu_step_subspaces before
/// imu_inside_start_from) and the worst of the step over the whole test window
/// (the subspace from its oldest keyframe). k: the round's newest keyframe. Not valid where the
/// IMU block has no finite worst subspace direction (other_tests_detect, no IMU rows, ∞).
void reportImuWorstSteps(const IntegrityRound& round, const integrity::EpochIntegrity& ei, std::uint64_t k,
                         IntegrityReport& rep);

}  // namespace imgiv::estimator
