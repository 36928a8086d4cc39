// imgiv run: the GNSS/INS sliding-window smoother over a dataset folder (issue 7); writes
// epochs.csv, trajectory.tum and summary.json into --out (estimator/dataset_runner.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <imgiv/estimator/dataset_runner.h>

#include "command_registry.h"

namespace {

struct Opts {
  std::string dataset;
  std::string out;
  int window = 10;
  double keyframe_interval = 0.5;
  int iterations = 20;
  double inflation = 60.0;
  double atmosphere_inflation = 1000.0;
  double duration = 0.0;
  std::vector<double> outage;
};

int run(const Opts& o) {
  imgiv::estimator::RunOptions ro;
  ro.dataset = o.dataset;
  ro.out_dir = o.out;
  ro.estimator.window_size = o.window;
  ro.estimator.keyframe_interval_s = o.keyframe_interval;
  ro.estimator.max_iterations = o.iterations;
  ro.gnss.correlated_inflation = o.inflation;
  ro.gnss.atmosphere_inflation = o.atmosphere_inflation;
  ro.max_duration_s = o.duration;
  if (o.outage.size() == 2) {
    ro.outage_start_s = o.outage[0];
    ro.outage_end_s = o.outage[1];
  }
  if (isatty(STDERR_FILENO))
    ro.progress = [](double f) { std::fprintf(stderr, "\r[%-50s] %3d%%", std::string(static_cast<int>(50 * f), '#').c_str(), static_cast<int>(100 * f)); };
  const imgiv::estimator::RunSummary s = imgiv::estimator::runDataset(ro);
  if (ro.progress) std::fprintf(stderr, "\n");
  std::cout << imgiv::estimator::toJson(s);
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("dataset", o->dataset, "dataset folder (docs/dataset-format.md)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--out", o->out, "output folder (epochs.csv, trajectory.tum, summary.json)")->required();
  app.add_option("--window", o->window, "keyframes in the window")->capture_default_str();
  app.add_option("--keyframe-interval", o->keyframe_interval, "seconds between keyframes")->capture_default_str();
  app.add_option("--iterations", o->iterations, "LM iterations per epoch at most")->capture_default_str();
  app.add_option("--correlated-inflation", o->inflation,
                 "variance factor of the multipath (15 s correlation)")->capture_default_str();
  app.add_option("--atmosphere-inflation", o->atmosphere_inflation,
                 "variance factor of the troposphere/ionosphere residuals (1800 s correlation)")->capture_default_str();
  app.add_option("--duration", o->duration, "stop after this many seconds of data (0: all)")->capture_default_str();
  app.add_option("--gnss-outage", o->outage, "START END: drop every GNSS measurement in [START, END) s from the start")
      ->expected(2);
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kRun{"run", "GNSS/INS sliding-window smoother over a dataset", setup};

}  // namespace
