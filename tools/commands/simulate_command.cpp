// imgiv simulate: writes a simulated dataset (docs/dataset-format.md) of the paper's
// sports-field experiment, with one of its six fault modes or a YAML fault file.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "command_registry.h"
#include "imgiv/sim/simulator.h"

namespace {

struct Opts {
  std::string scenario = "sports-field";
  std::string faults = "none";
  std::uint64_t seed = 1;
  std::string out;
  double duration = 1500.0;
  std::string rig = "euroc";
  std::string nav;
  bool images = false;
  bool quiet = false;
};

int run(const Opts& o) {
  const auto t0 = std::chrono::steady_clock::now();
  imgiv::sim::SimulationOptions so;
  so.scenario = o.scenario;
  so.faults = o.faults;
  so.seed = o.seed;
  so.duration_s = o.duration;
  so.rig = o.rig;
  so.nav_file = o.nav;
  so.images = o.images;
  so.log = o.quiet ? nullptr : &std::cerr;
  const imgiv::sim::SimulationResult result = imgiv::sim::runSimulation(so);
  imgiv::sim::writeDataset(result, o.out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.quiet) std::cerr << "wrote " << o.out << " in " << s << " s\n";
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--scenario", o->scenario, "Scenario (sports-field)")->capture_default_str();
  app.add_option("--faults", o->faults, "none|imu|gnss|gnss+imu|vision|vision+imu or a YAML fault file")
      ->capture_default_str();
  app.add_option("--seed", o->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  app.add_option("--out", o->out, "Output dataset folder")->required();
  app.add_option("--duration", o->duration, "Length of the run in seconds")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--rig", o->rig, "euroc (pinhole, EuRoC cam0) or gvins (MEI, the paper's rig)")
      ->capture_default_str()->check(CLI::IsMember({"euroc", "gvins"}));
  app.add_option("--nav", o->nav, "Take the ephemerides from this RINEX navigation file")->check(CLI::ExistingFile);
  app.add_flag("--images", o->images, "Also render grayscale frames into cam0/data/");
  app.add_flag("--quiet", o->quiet, "No progress output");
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kReg{"simulate", "Simulate the sports-field dataset with fault injection",
                                             setup};

}  // namespace
