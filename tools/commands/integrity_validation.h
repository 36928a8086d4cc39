#pragma once
// Shared by `imgiv table`, `imgiv montecarlo` and `imgiv consistency`: the six fault modes of
// the paper's section V in Table I's order with the paper's numbers, short fault schedules for
// runs shorter than the 1500 s scenario, the --seeds range, dataset simulation, parallel runs,
// and the Clopper-Pearson bound. Header only (the tools glob only *_command.cpp).
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <boost/math/distributions/beta.hpp>

#include <imgiv/app/dataset_runner.h>
#include <imgiv/sim/dataset_csv.h>
#include <imgiv/sim/simulator.h>

namespace imgiv::tools::validation {

/// One column of the paper's Table I. The table's modes are written with over-bars for the
/// fault-free sensors; in the order of the paper's list in section V and of Table I:
/// ḠĪV̄ (none), GĪV̄ (GNSS), GIV̄ (GNSS+IMU), ḠĪV (vision), ḠIV (vision+IMU), ḠIV̄ (IMU).
struct PaperMode {
  const char* mode;        // the simulator's name (sim/fault_schedule.h)
  const char* label;       // the paper's mode, faulty sensors without a bar
  double avg_error_m;      // Table I, "Average error (m)"
  double avg_peb_m;        // Table I, "Average position error bounding (m)"
  double availability_pct; // Table I, "Availability (%)"
};

inline const std::vector<PaperMode>& paperModes() {
  static const std::vector<PaperMode> modes = {
      {"none", "ḠĪV̄", 0.65, 5.49, 100.0},       {"gnss", "GĪV̄", 0.65, 3.50, 100.0},
      {"gnss+imu", "GIV̄", 0.67, 3.87, 100.0},   {"vision", "ḠĪV", 0.64, 3.85, 100.0},
      {"vision+imu", "ḠIV", 0.66, 2.76, 100.0}, {"imu", "ḠIV̄", 0.64, 4.54, 100.0}};
  return modes;
}

inline const PaperMode* findPaperMode(const std::string& mode) {
  for (const PaperMode& m : paperModes())
    if (mode == m.mode) return &m;
  return nullptr;
}

/// "A:B" → the seeds A, A+1, ..., B−1 as {A, B}; throws std::invalid_argument naming --seeds.
inline std::pair<std::uint64_t, std::uint64_t> parseSeedRange(const std::string& s) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) throw std::invalid_argument("--seeds: expected A:B (seeds A..B-1), got '" + s + "'");
  std::size_t used_a = 0, used_b = 0;
  std::uint64_t a = 0, b = 0;
  try {
    a = std::stoull(s.substr(0, colon), &used_a);
    b = std::stoull(s.substr(colon + 1), &used_b);
  } catch (const std::exception&) {
    used_a = used_b = 0;
  }
  if (used_a != colon || used_b != s.size() - colon - 1 || colon == 0)
    throw std::invalid_argument("--seeds: expected A:B with whole numbers, got '" + s + "'");
  if (b <= a) throw std::invalid_argument("--seeds A:B needs B > A (B is excluded), got '" + s + "'");
  return {a, b};
}

/// "a,b,c" → {a, b, c}; "all" → the six modes in Table I's order. Throws on an unknown mode.
inline std::vector<std::string> parseModes(const std::string& list) {
  std::vector<std::string> out;
  if (list == "all") {
    for (const PaperMode& m : paperModes()) out.push_back(m.mode);
    return out;
  }
  std::stringstream ss(list);
  std::string m;
  while (std::getline(ss, m, ',')) {
    if (m.empty()) continue;
    if (!findPaperMode(m))
      throw std::invalid_argument("unknown mode '" + m + "' (none, gnss, gnss+imu, vision, vision+imu, imu, or all)");
    out.push_back(m);
  }
  if (out.empty()) throw std::invalid_argument("--modes: no mode given");
  return out;
}

/// The faults of a mode placed inside a run of duration_s seconds: one window per faulty sensor
/// from duration/2 for min(20 s, duration/6), with the paper's magnitudes (section V: IMU
/// 0.15 m/s² on the accelerometer and 0.02 rad/s on the gyroscope, all axes; 15 m on all the
/// pseudoranges of one GPS satellite chosen by the simulator; 5 px on every feature). The YAML
/// format of sim/fault_schedule.h (docs/dataset-format.md); times from the start of the run.
inline std::string shortFaultYaml(const std::string& mode, double duration_s) {
  const double start = std::round(duration_s / 2.0);
  const double end = start + std::min(20.0, std::round(duration_s / 6.0));
  std::ostringstream y;
  y << "# imgiv: mode " << mode << " shortened to a " << duration_s << " s run\nfaults:\n";
  auto window = [&] { return ", start: " + std::to_string(start) + ", end: " + std::to_string(end) + "}\n"; };
  const bool imu = mode == "imu" || mode == "gnss+imu" || mode == "vision+imu";
  const bool gnss = mode == "gnss" || mode == "gnss+imu";
  const bool vision = mode == "vision" || mode == "vision+imu";
  if (imu) {
    y << "  - {sensor: imu, component: accelerometer, magnitude: 0.15" << window();
    y << "  - {sensor: imu, component: gyroscope, magnitude: 0.02" << window();
  }
  if (gnss) y << "  - {sensor: gnss, observable: pseudorange, magnitude: 15, select: {system: G, count: 1}" << window();
  if (vision) y << "  - {sensor: vision, magnitude: 5, features: all" << window();
  if (!imu && !gnss && !vision) y.str("# imgiv: mode none\nfaults: []\n");
  return y.str();
}

/// Simulates the sports field (seed, duration) with `faults` (a mode name or a YAML file) into
/// dir, unless dir already holds a dataset (config.yaml): returns false then.
inline bool simulateIfMissing(const std::filesystem::path& dir, const std::string& faults, std::uint64_t seed,
                              double duration_s) {
  if (std::filesystem::exists(dir / "config.yaml")) return false;
  sim::SimulationOptions so;
  so.faults = faults;
  so.seed = seed;
  so.duration_s = duration_s;
  const std::filesystem::path tmp = dir.string() + ".partial";
  std::filesystem::remove_all(tmp);
  sim::writeDataset(sim::runSimulation(so), tmp.string());
  std::filesystem::remove_all(dir);
  std::filesystem::rename(tmp, dir);  // a dataset folder is complete or absent
  return true;
}

/// GPS seconds of a dataset's first IMU sample (the time origin of faults.yaml's start/end).
inline double datasetStartGps(const std::filesystem::path& dir) {
  const std::vector<sim::ImuCsvRow> imu = sim::readImuCsv((dir / "imu.csv").string());
  if (imu.empty()) throw std::runtime_error((dir / "imu.csv").string() + ": no sample");
  return static_cast<double>(imu.front().t_ns) * 1e-9;
}

/// Runs tasks[0..n) on `jobs` threads (each task is independent: its own dataset, estimator and
/// output folder). The first exception is rethrown after all threads end.
inline void runParallel(std::size_t n, int jobs, const std::function<void(std::size_t)>& task) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        task(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, jobs) - 1; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

/// One-sided Clopper-Pearson upper bound of a binomial rate, k events in n trials, confidence c:
/// the p with P(X ≤ k | n, p) = 1 − c, i.e. the c-quantile of Beta(k + 1, n − k); 1 when k = n.
inline double clopperPearsonUpper(long long k, long long n, double confidence) {
  if (n <= 0) return 1.0;
  if (k >= n) return 1.0;
  const boost::math::beta_distribution<> b(static_cast<double>(k + 1), static_cast<double>(n - k));
  return boost::math::quantile(b, confidence);
}

/// RunOptions of an integrity run of the validation (paper variant alongside the fused PEB).
inline app::RunOptions integrityRun(const std::string& dataset, const std::string& out, double duration_s,
                                          bool exclusion, double time_budget_s) {
  app::RunOptions ro;
  ro.dataset = dataset;
  ro.out_dir = out;
  ro.max_duration_s = duration_s;
  ro.estimator.time_budget_s = time_budget_s;
  ro.estimator.integrity.enabled = true;
  ro.estimator.integrity.exclusion = exclusion;
  ro.estimator.integrity.peb = estimator::PebVariant::kFused;
  ro.estimator.integrity.paper_peb_alongside = true;
  return ro;
}

}  // namespace imgiv::tools::validation
