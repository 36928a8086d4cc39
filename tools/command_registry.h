#pragma once
// Subcommands of the imgiv program register themselves here, one file each under commands/:
//   static const imgiv::tools::CommandRegistration kSpp{"spp", "Single point positioning", setupSpp};
// setup adds the subcommand's options to the CLI11 app and returns the function that runs it.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace imgiv::tools {

using CommandRun = std::function<int()>;
using CommandSetup = std::function<CommandRun(CLI::App& subcommand)>;

struct CommandEntry {
  std::string name;
  std::string description;
  CommandSetup setup;
};

std::vector<CommandEntry>& commandRegistry();

struct CommandRegistration {
  CommandRegistration(std::string name, std::string description, CommandSetup setup) {
    commandRegistry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

}  // namespace imgiv::tools
