#pragma once
// The command-line names of CameraOptions::landmark_exit, for every tool that takes it (imgiv
// run, imgiv table, window_dump). Header only (the tools glob only *_command.cpp).
#include <string>
#include <vector>

#include <imgiv/estimator/vision_landmarks.h>

#include "option_names.h"

namespace imgiv::tools {

inline constexpr OptionNames<estimator::LandmarkExit, 3> kLandmarkExitNames{{
    {"marginalize", estimator::LandmarkExit::kMarginalize},
    {"reanchor", estimator::LandmarkExit::kReanchor},
    {"drop", estimator::LandmarkExit::kDrop},
}};

inline std::vector<std::string> landmarkExitChoices() { return optionChoices(kLandmarkExitNames); }
inline std::string landmarkExitName(estimator::LandmarkExit exit) {
  return optionName(kLandmarkExitNames, exit, "landmark exit");
}
inline estimator::LandmarkExit landmarkExitFromName(const std::string& name) {
  return optionValue(kLandmarkExitNames, name, "landmark exit");
}

}  // namespace imgiv::tools
