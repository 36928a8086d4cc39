#pragma once
// Small helpers the window benchmarks share: a reporter that keeps Google Benchmark's
// medians, a median of samples, a wall-clock timer, the log-log least-squares exponent, and
// an option "--markdown=FILE" that the benchmarks strip from argv before Google Benchmark
// sees it (scripts/bench collects the files into benchmarks/RESULTS.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace imgiv::bench {

class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.aggregate_name == "median") {
        std::string name = run.run_name.str();
        for (const char* suffix : {"/process_time", "/real_time"})
          if (auto pos = name.find(suffix); pos != std::string::npos) name.erase(pos, std::string(suffix).size());
        medians[name] = run.GetAdjustedRealTime() * unit(run);
        cpu_medians[name] = run.GetAdjustedCPUTime() * unit(run);
      }
    ConsoleReporter::ReportRuns(runs);
  }
  /// Median wall time in seconds by benchmark name (e.g. "BM_X/threads:1", without "_median" and
  /// the "/process_time" of MeasureProcessCPUTime).
  std::map<std::string, double> medians;
  /// The same for the process CPU time (all threads), robust to a loaded machine.
  std::map<std::string, double> cpu_medians;

 private:
  static double unit(const Run& run) {
    switch (run.time_unit) {
      case benchmark::kNanosecond: return 1e-9;
      case benchmark::kMicrosecond: return 1e-6;
      case benchmark::kMillisecond: return 1e-3;
      default: return 1.0;
    }
  }
};

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/// Process CPU time [s] (all threads).
inline double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Slope of log y against log x by least squares: y ∝ x^slope.
inline double growthExponent(const std::vector<double>& x, const std::vector<double>& y) {
  const int n = static_cast<int>(x.size());
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) mx += std::log(x[i]) / n, my += std::log(y[i]) / n;
  double sxy = 0, sxx = 0;
  for (int i = 0; i < n; ++i) {
    const double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

/// Removes "--NAME=VALUE" from argv and returns VALUE ("" when absent).
inline std::string takeOption(std::vector<char*>& args, const std::string& name) {
  const std::string prefix = "--" + name + "=";
  for (auto it = args.begin(); it != args.end(); ++it)
    if (std::string(*it).rfind(prefix, 0) == 0) {
      std::string v = std::string(*it).substr(prefix.size());
      args.erase(it);
      return v;
    }
  return "";
}
inline bool takeFlag(std::vector<char*>& args, const std::string& name) {
  const std::string flag = "--" + name;
  for (auto it = args.begin(); it != args.end(); ++it)
    if (flag == *it) {
      args.erase(it);
      return true;
    }
  return false;
}

}  // namespace imgiv::bench
