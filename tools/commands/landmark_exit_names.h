#pragma once
// The command-line names of CameraOptions::landmark_exit, for every tool that takes it (imgiv
// run, imgiv table, window_dump). Header only (the tools glob only *_command.cpp).
#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <imgiv/estimator/vision_landmarks.h>

namespace imgiv::tools {

inline constexpr std::array<std::pair<const char*, estimator::LandmarkExit>, 3> kLandmarkExitNames{{
    {"marginalize", estimator::LandmarkExit::kMarginalize},
    {"reanchor", estimator::LandmarkExit::kReanchor},
    {"drop", estimator::LandmarkExit::kDrop},
}};

inline std::vector<std::string> landmarkExitChoices() {
  std::vector<std::string> names;
  for (const auto& [name, exit] : kLandmarkExitNames) names.emplace_back(name);
  return names;
}

inline std::string landmarkExitName(estimator::LandmarkExit exit) {
  for (const auto& [name, e] : kLandmarkExitNames)
    if (e == exit) return name;
  throw std::logic_error("landmarkExitName: a LandmarkExit without a name");
}

inline estimator::LandmarkExit landmarkExitFromName(const std::string& name) {
  for (const auto& [n, exit] : kLandmarkExitNames)
    if (name == n) return exit;
  throw std::invalid_argument("unknown landmark exit '" + name + "' (marginalize, reanchor or drop)");
}

}  // namespace imgiv::tools
