// Soak run, a tool rather than a CI test (a 1500 s run takes minutes): simulates the
// sports field with every paper fault mode in sequence and a 60 s GNSS outage
// (soak_faults.yaml) into DIR/data unless it is there, then, in a fresh process (the
// simulation's freed heap would hide growth), runs app::runDataset with integrity on
// and samples the resident set size (VmRSS of /proc/self/status) every 100 GNSS epochs from the
// runner's progress callback. Reports the peak (VmHWM, getrusage) and the growth of VmRSS after
// the first minute of data: (max VmRSS after 60 s − VmRSS at 60 s) / VmRSS at 60 s (target ≤ 5 %).
//   reliability_soak [--duration S] [--faults FILE] [--dir DIR] [--keep]
// Exit status 0 when the growth is within 5 %, 1 when not, 2 on an error.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/sim/simulator.h"

namespace {

// A field of /proc/self/status in kB (VmRSS, VmHWM); -1 when absent.
long statusKb(const std::string& field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field + ":", 0) == 0) return std::atol(line.c_str() + field.size() + 1);
  return -1;
}

struct Sample {
  double t_data_s;  // seconds of data processed
  long rss_kb;
};

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  double duration = 1500.0;
  std::string faults = std::string(IMGIV_SOURCE_DIR) + "/tests/reliability/soak_faults.yaml";
  fs::path dir = fs::temp_directory_path() / ("imgiv_soak_" + std::to_string(::getpid()));
  bool keep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration" && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (a == "--faults" && i + 1 < argc) faults = argv[++i];
    else if (a == "--dir" && i + 1 < argc) dir = argv[++i];
    else if (a == "--keep") keep = true;
    else {
      std::cerr << "usage: reliability_soak [--duration S] [--faults FILE] [--dir DIR] [--keep]\n";
      return 2;
    }
  }
  try {
    const auto w0 = std::chrono::steady_clock::now();
    const fs::path data = dir / "data";
    if (!fs::exists(data / "config.yaml")) {
      imgiv::sim::SimulationOptions o;
      o.duration_s = duration;
      o.seed = 1;
      o.faults = faults;
      imgiv::sim::writeDataset(imgiv::sim::runSimulation(o), data.string());
      // The freed simulation stays in this process's heap (≈ 400 MiB of VmRSS for 1500 s) and
      // would hide the run's growth: run it in a fresh process on the files just written.
      std::cout << "simulated " << duration << " s in "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count()
                << " s; running in a fresh process" << std::endl;
      std::vector<char*> args(argv, argv + argc);
      std::string dir_arg = dir.string(), keep_arg = "--keep";
      args.push_back(const_cast<char*>("--dir"));
      args.push_back(dir_arg.data());
      if (!keep) args.push_back(keep_arg.data());  // the child keeps the data; this one removes it
      args.push_back(nullptr);
      const pid_t child = fork();
      if (child == 0) {
        execv("/proc/self/exe", args.data());
        _exit(2);
      }
      int status = 0;
      waitpid(child, &status, 0);
      if (!keep) fs::remove_all(dir);
      return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
    }
    std::cout << "VmRSS before the run " << statusKb("VmRSS") / 1024.0 << " MiB" << std::endl;

    std::vector<Sample> samples;
    imgiv::app::RunOptions ro;
    ro.dataset = data.string();
    ro.out_dir = (dir / "run").string();
    ro.estimator.integrity.enabled = true;
    ro.progress = [&](double fraction) {
      samples.push_back({fraction * duration, statusKb("VmRSS")});
      if (samples.size() % 15 == 0)
        std::cout << "  " << samples.back().t_data_s << " s of data: VmRSS " << samples.back().rss_kb / 1024.0
                  << " MiB" << std::endl;
    };
    const auto r0 = std::chrono::steady_clock::now();
    const imgiv::app::RunSummary s = imgiv::app::runDataset(ro);
    const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    samples.push_back({duration, statusKb("VmRSS")});

    long at_minute = -1, max_after = 0;
    for (const Sample& x : samples) {
      if (at_minute < 0 && x.t_data_s >= 60.0) at_minute = x.rss_kb;
      if (at_minute >= 0) max_after = std::max(max_after, x.rss_kb);
    }
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double growth = at_minute > 0 ? static_cast<double>(max_after - at_minute) / static_cast<double>(at_minute) : 0;
    std::cout << "run: " << run_s << " s wall for " << duration << " s of data; " << s.gnss_epochs << " GNSS epochs, "
              << s.output_epochs << " results (ok " << s.ok << ", degraded " << s.degraded << ", not initialized "
              << s.not_initialized << ", failed " << s.failed << "), " << s.keyframes << " keyframes\n"
              << "integrity: evaluated " << s.integrity.evaluated_epochs << ", available " << s.integrity.available_epochs
              << ", misleading " << s.integrity.misleading << ", detections " << s.integrity.detections << "\n"
              << "memory: VmRSS at 60 s of data " << at_minute / 1024.0 << " MiB, largest after it "
              << max_after / 1024.0 << " MiB, at the end " << samples.back().rss_kb / 1024.0 << " MiB; growth after the first minute "
              << 100.0 * growth << " % (target <= 5 %); peak VmHWM " << statusKb("VmHWM") / 1024.0
              << " MiB, ru_maxrss " << ru.ru_maxrss / 1024.0 << " MiB\n";
    std::ofstream csv(dir / "soak_rss.csv");
    csv << "t_data_s,vmrss_kb\n";
    for (const Sample& x : samples) csv << x.t_data_s << "," << x.rss_kb << "\n";
    std::cout << "VmRSS samples: " << (dir / "soak_rss.csv").string() << "\n";
    if (!keep) fs::remove_all(data);
    return growth <= 0.05 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "reliability_soak: " << e.what() << "\n";
    return 2;
  }
}
