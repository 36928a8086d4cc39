// imgiv: the command-line program. Each subcommand lives in commands/<name>_command.cpp.
#include <algorithm>
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "imgiv/core/version.h"

namespace imgiv::tools {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace imgiv::tools

int main(int argc, char** argv) {
  using namespace imgiv::tools;
  CLI::App app{"imgiv: tightly-coupled GNSS/INS/Vision smoothing with integrity monitoring"};
  app.set_version_flag("--version", std::string("imgiv ") + imgiv::kVersion);
  app.require_subcommand(1);
  auto& registry = commandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  std::map<CLI::App*, CommandRun> runs;
  for (const CommandEntry& entry : registry) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    runs[sub] = entry.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runs)
      if (sub->parsed()) return run();
  } catch (const std::exception& e) {
    std::cerr << "imgiv " << app.get_subcommands().front()->get_name() << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
