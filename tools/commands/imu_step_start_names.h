#pragma once
// The command-line names of IntegrityOptions::imu_step_starts and imu_fault_ramps, for every
// tool that takes them (imgiv run, imgiv table, imgiv sweep). Header only (the tools glob only
// *_command.cpp).
#include <string>
#include <vector>

#include <imgiv/estimator/integrity_options.h>

#include "option_names.h"

namespace imgiv::tools {

inline constexpr OptionNames<estimator::ImuStepStarts, 3> kImuStepStartNames{{
    {"keyframes", estimator::ImuStepStarts::kKeyframes},
    {"samples", estimator::ImuStepStarts::kSamples},
    {"interval-increments", estimator::ImuStepStarts::kIntervalIncrements},
}};

inline std::vector<std::string> imuStepStartChoices() { return optionChoices(kImuStepStartNames); }
inline std::string imuStepStartsName(estimator::ImuStepStarts starts) {
  return optionName(kImuStepStartNames, starts, "IMU step start");
}
inline estimator::ImuStepStarts imuStepStartsFromName(const std::string& name) {
  return optionValue(kImuStepStartNames, name, "IMU step starts");
}

/// The help text of --imu-step-starts.
inline constexpr const char* kImuStepStartsHelp =
    "where the I mode's IMU step faults may start in the test window: keyframes (at its keyframes only), samples "
    "(also at any IMU sample inside an interval: the exact set, the default) or interval-increments (also any "
    "change of one interval's pre-integrated increments: a loose superset) (IntegrityOptions::imu_step_starts)";

/// --imu-fault-shapes: IntegrityOptions::imu_fault_ramps by name.
inline constexpr OptionNames<bool, 2> kImuFaultShapeNames{{{"steps", false}, {"steps+ramps", true}}};
inline std::vector<std::string> imuFaultShapeChoices() { return optionChoices(kImuFaultShapeNames); }
inline std::string imuFaultShapesName(bool ramps) { return optionName(kImuFaultShapeNames, ramps, "IMU fault shape"); }
inline bool imuFaultRampsFromName(const std::string& name) {
  return optionValue(kImuFaultShapeNames, name, "IMU fault shapes");
}
inline constexpr const char* kImuFaultShapesHelp =
    "the I mode's IMU faults from each start: steps (the default), or steps+ramps (a step and a constant drift of "
    "any axes of both sensors, and their sums; about twice the I mode's bound) (IntegrityOptions::imu_fault_ramps)";

}  // namespace imgiv::tools
