#pragma once
// What the tests of the imgiv commands share: a scratch folder of their own and running the
// imgiv program (IMGIV_BINARY, set by tests/tools/CMakeLists.txt) as a user does.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace imgiv::testing {

/// temp/imgiv_tools_NAME_PID, emptied.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("imgiv_tools_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d;
}

/// Runs `imgiv ARGS` with its output in log; returns std::system's status.
inline int imgiv(const std::string& args, const std::filesystem::path& log) {
  const std::string cmd = std::string(IMGIV_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

}  // namespace imgiv::testing
