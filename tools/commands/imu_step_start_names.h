#pragma once
// The command-line names of IntegrityOptions::imu_step_starts, for every tool that takes it
// (imgiv run, imgiv table, imgiv sweep). Header only (the tools glob only *_command.cpp).
#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <imgiv/estimator/integrity_options.h>

namespace imgiv::tools {

inline constexpr std::array<std::pair<const char*, estimator::ImuStepStarts>, 3> kImuStepStartNames{{
    {"keyframes", estimator::ImuStepStarts::kKeyframes},
    {"samples", estimator::ImuStepStarts::kSamples},
    {"interval-increments", estimator::ImuStepStarts::kIntervalIncrements},
}};

inline std::vector<std::string> imuStepStartChoices() {
  std::vector<std::string> names;
  for (const auto& [name, starts] : kImuStepStartNames) names.emplace_back(name);
  return names;
}

inline std::string imuStepStartsName(estimator::ImuStepStarts starts) {
  for (const auto& [name, s] : kImuStepStartNames)
    if (s == starts) return name;
  throw std::logic_error("imuStepStartsName: an ImuStepStarts without a name");
}

inline estimator::ImuStepStarts imuStepStartsFromName(const std::string& name) {
  for (const auto& [n, starts] : kImuStepStartNames)
    if (name == n) return starts;
  throw std::invalid_argument("unknown IMU step starts '" + name + "' (keyframes, samples or interval-increments)");
}

/// The help text of --imu-step-starts.
inline constexpr const char* kImuStepStartsHelp =
    "where the I mode's IMU step faults may start in the test window: keyframes (at its keyframes only), samples "
    "(also at any IMU sample inside an interval: the exact set, the default) or interval-increments (also any "
    "change of one interval's pre-integrated increments: a loose superset) (IntegrityOptions::imu_step_starts)";

}  // namespace imgiv::tools
