#pragma once
// The G and V modes' worst measurement faults of a round (IntegrityReport::gnss_worst,
// vision_worst) from the monitor's worst row groups (integrity::WorstGroupFault: the GNSS
// block's groups are the satellites of WindowRows::satellite_fault_rows, the vision block's the
// features of vision_feature_rows then the frames of vision_frame_rows, as blockSpecs builds
// them) and, for G, the worst fault that started at an older keyframe and persists
// (integrity::WorstFault over WindowRows::satellite_persisting), for V, the worst camera offset
// (integrity::WorstFault over cameraOffsetBasis):
// the group's name and, per row, its keyframe's time, what it measures and u σ.
#include <cstdint>
#include <map>

#include "imgiv/estimator/integrity_options.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "integrity_round.h"

namespace imgiv::estimator {

/// Into rep (fused variant; not valid where the block has no exactly solved group with a finite
/// slope). keyframe_t: each keyframe's time [GPS s].
void reportMeasurementWorstFaults(const IntegrityRound& round, const integrity::EpochIntegrity& ei,
                                  const std::map<std::uint64_t, double>& keyframe_t, IntegrityReport& rep);

}  // namespace imgiv::estimator
