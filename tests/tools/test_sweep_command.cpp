// imgiv sweep run as a user runs it (the imgiv binary, 2 magnitudes × 2 seeds of a 40 s sports
// field), every count checked against an independent recount from the epochs.csv each run wrote
// and the faults.yaml of its dataset; and the one-sided Clopper-Pearson bound
// (validation::clopperPearsonUpper) against closed forms and a bisection on the binomial tail.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>


#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_test_support.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "csv_split.h"
#include "imgiv/sim/fault_schedule.h"
#include "integrity_validation.h"
#include "sweep_directions.h"

namespace {

namespace fs = std::filesystem;
using imgiv::testing::csvColumns;
using imgiv::testing::csvHeaderLine;
using imgiv::testing::splitCsv;
using imgiv::tools::validation::clopperPearsonUpper;
using nlohmann::json;

// P(X ≤ k) for X ~ Binomial(n, p), summed term by term in logs.
double binomialCdf(long long k, long long n, double p) {
  double sum = 0;
  for (long long i = 0; i <= k; ++i)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(p) +
                    (n - i) * std::log1p(-p));
  return sum;
}

// The p with P(X ≤ k | n, p) = 1 − c, by bisection (the tail falls with p).
double upperByBisection(long long k, long long n, double c) {
  double lo = 0, hi = 1;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (binomialCdf(k, n, mid) > 1 - c ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(ClopperPearson, MatchesClosedFormsAndTheBinomialTail) {
  for (long long n : {1LL, 7LL, 100LL, 5000LL, 1000000LL}) {
    // 0 of n: (1 − p)^n = 1 − c.
    EXPECT_NEAR(clopperPearsonUpper(0, n, 0.95), 1 - std::pow(0.05, 1.0 / n), 1e-12) << n;
    EXPECT_NEAR(clopperPearsonUpper(0, n, 0.99), 1 - std::pow(0.01, 1.0 / n), 1e-12) << n;
    // n − 1 of n: 1 − p^n = 1 − c.
    if (n > 1) {
      EXPECT_NEAR(clopperPearsonUpper(n - 1, n, 0.95), std::pow(0.95, 1.0 / n), 1e-10) << n;
    }
    EXPECT_EQ(clopperPearsonUpper(n, n, 0.95), 1.0);
  }
  EXPECT_NEAR(clopperPearsonUpper(0, 5000, 0.95), 5.990e-4, 1e-7);  // the "rule of three", 3 / n
  for (auto [k, n] : {std::pair{1LL, 10LL}, {3LL, 50LL}, {2LL, 2000LL}, {17LL, 400LL}}) {
    const double expect = upperByBisection(k, n, 0.95);
    EXPECT_NEAR(clopperPearsonUpper(k, n, 0.95), expect, 1e-9 * expect) << k << " of " << n;
  }
  EXPECT_EQ(clopperPearsonUpper(0, 0, 0.95), 1.0);
}

using imgiv::testing::imgiv;
using imgiv::testing::scratch;

// A value of faults.yaml's fault entries, "  key: value" (the first one).
double yamlNumber(const fs::path& file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find(key + ": ");
    if (at != std::string::npos && line.find_first_not_of(" -") == at) return std::stod(line.substr(at + key.size() + 2));
  }
  ADD_FAILURE() << file << ": no " << key;
  return NAN;
}

struct SweepRecount {
  long long epochs = 0, misleading = 0, hmi = 0, available = 0, detections = 0, exclusions = 0;
  long long fault_epochs = 0, fault_misleading = 0, fault_hmi = 0, fault_alarms = 0;
  double hpe_max = 0, hpeb_min = INFINITY, fault_hpe_max = 0, fault_hpeb_min = INFINITY;
};

// The evaluated epochs of epochs.csv, the fault's epochs being start ≤ t < end + 5 s.
SweepRecount recount(const fs::path& csv, double start_gps, double end_gps) {
  std::ifstream in(csv);
  EXPECT_TRUE(in.good()) << csv;
  std::string line;
  line = csvHeaderLine(in);
  std::map<std::string, std::size_t> col = csvColumns(line);
  SweepRecount r;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = splitCsv(line);
    if (f[col.at("integrity_evaluated")] != "1" || f[col.at("hpe")].empty()) continue;
    // Before the yaw is aligned the SPP answers (summary.json's yaw_unobservable, not the monitor's).
    if (f[col.at("reason")].find("yaw unobservable") != std::string::npos) continue;
    const std::string hpeb_text = f[col.at("hpeb")];
    const double hpe = std::stod(f[col.at("hpe")]), hpeb = hpeb_text == "inf" ? INFINITY : std::stod(hpeb_text);
    const bool available = f[col.at("available")] == "1", misleading = hpe > hpeb;
    ++r.epochs;
    r.misleading += misleading;
    r.hmi += misleading && available;
    r.available += available;
    r.detections += f[col.at("fault_detected")] == "1";
    const std::string excluded = f[col.at("excluded")];
    if (!excluded.empty()) r.exclusions += 1 + std::count(excluded.begin(), excluded.end(), ';');
    r.hpe_max = std::max(r.hpe_max, hpe);
    r.hpeb_min = std::min(r.hpeb_min, hpeb);
    const double t = std::stod(f[col.at("t_gps_s")]);
    if (t < start_gps - 1e-6 || t >= end_gps + 5.0 - 1e-6) continue;
    ++r.fault_epochs;
    r.fault_misleading += misleading;
    r.fault_hmi += misleading && available;
    r.fault_alarms += f[col.at("fault_remaining")] == "1";
    r.fault_hpe_max = std::max(r.fault_hpe_max, hpe);
    r.fault_hpeb_min = std::min(r.fault_hpeb_min, hpeb);
  }
  return r;
}

void expectCounts(const json& j, const SweepRecount& c, const std::string& where) {
  EXPECT_EQ(j.at("epochs").get<long long>(), c.epochs) << where;
  EXPECT_EQ(j.at("misleading").get<long long>(), c.misleading) << where;
  EXPECT_EQ(j.at("hazardously_misleading").get<long long>(), c.hmi) << where;
  EXPECT_EQ(j.at("available").get<long long>(), c.available) << where;
  EXPECT_EQ(j.at("detections").get<long long>(), c.detections) << where;
  EXPECT_EQ(j.at("exclusions").get<long long>(), c.exclusions) << where;
  EXPECT_EQ(j.at("fault_epochs").get<long long>(), c.fault_epochs) << where;
  EXPECT_EQ(j.at("fault_misleading").get<long long>(), c.fault_misleading) << where;
  EXPECT_EQ(j.at("fault_hazardously_misleading").get<long long>(), c.fault_hmi) << where;
  EXPECT_EQ(j.at("fault_alarms").get<long long>(), c.fault_alarms) << where;
  EXPECT_NEAR(j.at("hpe_max_m").get<double>(), c.hpe_max, 1e-8 * (1 + c.hpe_max)) << where;
  EXPECT_NEAR(j.at("hpeb_min_m").get<double>(), c.hpeb_min, 1e-8 * (1 + c.hpeb_min)) << where;
  EXPECT_NEAR(j.at("fault_hpe_max_m").get<double>(), c.fault_hpe_max, 1e-8 * (1 + c.fault_hpe_max)) << where;
  EXPECT_NEAR(j.at("fault_hpeb_min_m").get<double>(), c.fault_hpeb_min, 1e-8 * (1 + c.fault_hpeb_min)) << where;
}

// A magnitude's cell is the sum of its runs: the counts add, the extremes are the extremes.
void addRecount(SweepRecount& m, const SweepRecount& c) {
  for (auto [sum, one] : {std::pair{&m.epochs, c.epochs}, {&m.misleading, c.misleading}, {&m.hmi, c.hmi},
                          {&m.available, c.available}, {&m.detections, c.detections}, {&m.exclusions, c.exclusions},
                          {&m.fault_epochs, c.fault_epochs}, {&m.fault_misleading, c.fault_misleading},
                          {&m.fault_hmi, c.fault_hmi}, {&m.fault_alarms, c.fault_alarms}})
    *sum += one;
  m.hpe_max = std::max(m.hpe_max, c.hpe_max);
  m.hpeb_min = std::min(m.hpeb_min, c.hpeb_min);
  m.fault_hpe_max = std::max(m.fault_hpe_max, c.fault_hpe_max);
  m.fault_hpeb_min = std::min(m.fault_hpeb_min, c.fault_hpeb_min);
}

// Runs `imgiv sweep ARGS --out OUT` as a user does and reads its sweep.json (no runs, and the
// log in the failure, when the command fails).
json sweepJson(const std::string& args, const fs::path& out) {
  const int rc = imgiv("sweep " + args + " --out " + out.string(), out.string() + ".log");
  EXPECT_EQ(rc, 0) << std::ifstream(out.string() + ".log").rdbuf();
  if (rc != 0) return json{{"runs", json::array()}};
  return json::parse(std::ifstream(out / "sweep.json"));
}

// IMU, every axis of the accelerometer and the gyroscope, 0 and 0.6 m/s² (0.06 rad/s), a step
// at 20-30 s of 40 s, at P_HMI 1e-3 per epoch. Per run and per magnitude (the sums of the runs),
// every count equals the recount; the fault is the one asked for; the bound is the bisection's.
TEST(SweepCommand, CountsMatchAnIndependentRecountOfEachRun) {
  const fs::path out = scratch("sweep");
  const json sweep = sweepJson("--mode imu --direction accel+gyro --magnitudes 0,0.6 --seeds 1:3 --duration 40 "
                               "--fault-window 20:30 --p-hmi 1e-3 --keep-datasets --jobs 2",
                               out);
  ASSERT_FALSE(sweep.at("runs").empty());
  std::map<double, SweepRecount> per_magnitude;
  int runs = 0;
  for (const json& r : sweep.at("runs")) {
    ++runs;
    const fs::path run_out = r.at("out").get<std::string>();
    const double magnitude = r.at("magnitude").get<double>();
    const fs::path dataset = out / "datasets" / fs::relative(run_out, out / "runs");
    const fs::path faults = dataset / "faults.yaml";
    EXPECT_NEAR(yamlNumber(faults, "magnitude"), magnitude, 1e-12);
    EXPECT_NEAR(yamlNumber(faults, "start"), 20.0, 1e-12);
    const SweepRecount c = recount(run_out / "epochs.csv", yamlNumber(faults, "start_gps_s"), yamlNumber(faults, "end_gps_s"));
    EXPECT_GT(c.epochs, 40) << run_out;
    EXPECT_GT(c.fault_epochs, 20) << run_out;
    expectCounts(r, c, run_out.string());
    addRecount(per_magnitude[magnitude], c);
  }
  EXPECT_EQ(runs, 4);
  EXPECT_GT(per_magnitude.at(0.6).detections, 0);  // 0.6 m/s² is seen
  int cells = 0;
  for (const json& m : sweep.at("results")) {
    ++cells;
    const SweepRecount& c = per_magnitude.at(m.at("magnitude").get<double>());
    expectCounts(m, c, "magnitude " + m.at("magnitude").dump());
    const double upper = upperByBisection(c.fault_hmi, c.fault_epochs, 0.95);
    EXPECT_NEAR(m.at("p_hmi_given_fault_upper").get<double>(), upper, 1e-8 * upper);
    const double allocated = m.at("allocated_p_hmi_given_fault").get<double>();
    EXPECT_GT(allocated, 0.0);
    EXPECT_LT(allocated, 1.0);
    EXPECT_EQ(m.at("pass").get<bool>(), upper <= allocated);
    std::cout << "magnitude " << m.at("magnitude") << ": " << c.fault_hmi << " HMI of " << c.fault_epochs
              << " fault epochs, bound " << upper << ", allocated " << allocated << ", fault epochs' max HPE "
              << c.fault_hpe_max << ", min HPEB " << c.fault_hpeb_min << "\n";
  }
  EXPECT_EQ(cells, 2);
  // The CSV of a magnitude: one row per seed.
  std::ifstream csv(out / "magnitude-0.6.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

// The numbers of a CSV row by column name.
std::map<std::string, std::string> csvRow(const std::map<std::string, std::size_t>& col, const std::vector<std::string>& f) {
  std::map<std::string, std::string> out;
  for (const auto& [name, i] : col) out[name] = i < f.size() ? f[i] : "";
  return out;
}

// The probe's worst step over the test window at the first keyframe from t_gps on, from its
// worst_directions.csv, scaled as the sweep says: max(|accel|, |gyro| / 0.1) = 1.
std::vector<double> probeUnitStep(const fs::path& csv, double t_gps) {
  std::ifstream in(csv);
  EXPECT_TRUE(in.good()) << csv;
  std::string line = csvHeaderLine(in);
  const std::map<std::string, std::size_t> col = csvColumns(line);
  while (std::getline(in, line)) {
    auto row = csvRow(col, splitCsv(line));
    if (std::stod(row["t_gps_s"]) < t_gps - 1e-3 || row["imu_window_valid"] != "1") continue;
    std::vector<double> v;
    for (const char* c : {"accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"})
      v.push_back(std::stod(row[std::string("imu_window_") + c]));
    const double scale = std::max(std::hypot(v[0], v[1], v[2]), std::hypot(v[3], v[4], v[5]) / 0.1);
    for (double& x : v) x /= scale;
    return v;
  }
  ADD_FAILURE() << csv << ": no worst step from " << t_gps;
  return {};
}

// faults.yaml's vector of the first fault.
std::vector<double> yamlVector(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("vector: [");
    if (at == std::string::npos) continue;
    std::vector<double> v;
    std::stringstream ss(line.substr(at + 9));
    std::string x;
    while (std::getline(ss, x, ',')) v.push_back(std::stod(x));
    return v;
  }
  ADD_FAILURE() << file << ": no vector";
  return {};
}

// imu.csv rows: t [s from the first], gyroscope x y z, accelerometer x y z.
std::vector<std::vector<double>> imuRows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> r;
    for (const std::string& f : splitCsv(line)) r.push_back(std::stod(f));
    rows.push_back(r);
  }
  return rows;
}

// One run of a --direction worst sweep (2 seeds, magnitudes 0 and one other), with the datasets
// the sweep kept: the probe's (fault-free) and the faulty one's.
struct WorstRun {
  const json& r;
  fs::path run_out;
  double magnitude = 0.0;
  std::string seed;
  fs::path probe_data, faulty_data, faults;
  double start_gps = 0.0, end_gps = 0.0;
};

// For each run of a --direction worst sweep of `mode` whose faulty datasets are `faulty_label`
// ("ramp-0.5"): check_run, then its counts against the recount of its epochs.csv, and each
// magnitude's counts against the sum of its runs' recounts (4 runs, 2 magnitudes).
void expectWorstSweep(const json& sweep, const fs::path& out, const std::string& mode, const std::string& faulty_label,
                      const std::function<void(const WorstRun&)>& check_run) {
  ASSERT_FALSE(sweep.at("runs").empty());
  std::map<double, SweepRecount> per_magnitude;
  int runs = 0;
  for (const json& r : sweep.at("runs")) {
    ++runs;
    const std::string seed = "seed-" + std::to_string(r.at("seed").get<int>());
    const fs::path faulty_data = out / "datasets" / mode / "worst" / faulty_label / seed;
    const fs::path faults = faulty_data / "faults.yaml";
    const WorstRun w{r,
                     r.at("out").get<std::string>(),
                     r.at("magnitude").get<double>(),
                     seed,
                     out / "datasets" / mode / "worst" / "probe" / seed,
                     faulty_data,
                     faults,
                     yamlNumber(faults, "start_gps_s"),
                     yamlNumber(faults, "end_gps_s")};
    check_run(w);
    const SweepRecount c = recount(w.run_out / "epochs.csv", w.start_gps, w.end_gps);
    EXPECT_GT(c.fault_epochs, 20) << w.run_out;
    expectCounts(r, c, w.run_out.string());
    addRecount(per_magnitude[w.magnitude], c);
  }
  EXPECT_EQ(runs, 4);
  int cells = 0;
  for (const json& m : sweep.at("results")) {
    ++cells;
    expectCounts(m, per_magnitude.at(m.at("magnitude").get<double>()), "magnitude " + m.at("magnitude").dump());
  }
  EXPECT_EQ(cells, 2);
}

// --direction worst, ramps, 0 and 0.5 at 20-30 s of 40 s, 2 seeds: the fault injected is the
// probe's own reported worst step (its worst_directions.csv, scaled independently here), the IMU
// samples carry exactly magnitude · ramp · that step (against the probe's fault-free imu.csv),
// and every count is the recount of the run's epochs.csv.
TEST(SweepCommand, WorstDirectionIsTheMonitorsAndCountsMatchARecount) {
  const fs::path out = scratch("sweep_worst");
  const json sweep = sweepJson("--mode imu --direction worst --magnitudes 0,0.5 --seeds 1:3 --duration 40 "
                               "--shape ramp --fault-window 20:30 --p-hmi 1e-3 --keep-datasets --jobs 2",
                               out);
  expectWorstSweep(sweep, out, "imu", "ramp-0.5", [&](const WorstRun& w) {
    const json& r = w.r;
    const double magnitude = w.magnitude, start_gps = w.start_gps;
    const std::string& seed = w.seed;
    const fs::path &run_out = w.run_out, &probe_data = w.probe_data, &faulty_data = w.faulty_data, &faults = w.faults;
    if (magnitude == 0.0) {
      EXPECT_EQ(run_out, out / "runs" / "imu" / "worst" / "probe" / seed);  // the probe counts as magnitude 0
    } else {
      EXPECT_NEAR(yamlNumber(faults, "magnitude"), magnitude, 1e-12);
      const std::vector<double> unit = probeUnitStep(out / "runs" / "imu" / "worst" / "probe" / seed / "worst_directions.csv", start_gps);
      const std::vector<double> injected = yamlVector(faults);
      ASSERT_EQ(unit.size(), 6u);
      ASSERT_EQ(injected.size(), 6u);
      for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(injected[i], unit[i], 1e-8) << seed << " component " << i;
      for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r.at("worst_step").at("unit_step")[i].get<double>(), unit[i], 1e-8);
      // The samples: magnitude · (t − 20) / 10 · unit inside 20-30 s, nothing elsewhere.
      const auto faulty = imuRows(faulty_data / "imu.csv"), clean = imuRows(probe_data / "imu.csv");
      ASSERT_EQ(faulty.size(), clean.size());
      ASSERT_GT(faulty.size(), 7000u);
      for (std::size_t k = 0; k < faulty.size(); k += 3) {
        const double t = (faulty[k][0] - faulty[0][0]) * 1e-9;
        const double scale = t >= 20.0 - 1e-9 && t < 30.0 - 1e-9 ? magnitude * (t - 20.0) / 10.0 : 0.0;
        for (int a = 0; a < 3; ++a) {
          ASSERT_NEAR(faulty[k][1 + a] - clean[k][1 + a], scale * unit[3 + a], 1e-8) << "t " << t << " gyro " << a;
          ASSERT_NEAR(faulty[k][4 + a] - clean[k][4 + a], scale * unit[a], 1e-8) << "t " << t << " accel " << a;
        }
      }
    }
  });
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

// The probe's worst satellite fault at the first keyframe from t_gps on, from its
// worst_directions.csv: the satellite, and per keyframe (time from the first) the pseudorange
// and Doppler values of its rows, scaled so that the largest |pseudorange| is 1.
struct UnitProfile {
  std::string satellite;
  std::vector<std::array<double, 3>> entries;  // t_s, pseudorange, Doppler
};

UnitProfile probeUnitProfile(const fs::path& csv, double t_gps) {
  std::ifstream in(csv);
  EXPECT_TRUE(in.good()) << csv;
  std::string line = csvHeaderLine(in);
  const std::map<std::string, std::size_t> col = csvColumns(line);
  while (std::getline(in, line)) {
    auto row = csvRow(col, splitCsv(line));
    if (std::stod(row["t_gps_s"]) < t_gps - 1e-3 || row["gnss_valid"] != "1") continue;
    UnitProfile out{row["gnss_group"], {}};
    std::map<double, std::array<double, 3>> by_time;
    std::stringstream rows(row["gnss_profile"]);
    std::string one;
    while (rows >> one) {
      std::vector<std::string> f;
      std::stringstream fields(one);
      std::string x;
      while (std::getline(fields, x, ':')) f.push_back(x);
      EXPECT_EQ(f.size(), 5u) << one;
      if (f.size() != 5) continue;
      by_time[std::stod(f[0])][f[1] == "p" ? 1 : 2] += std::stod(f[3]);
    }
    double largest = 0.0;
    for (const auto& [t, e] : by_time) largest = std::max(largest, std::abs(e[1]));
    EXPECT_GT(largest, 0.0) << csv;
    for (auto [t, e] : by_time) out.entries.push_back({t - by_time.begin()->first, e[1] / largest, e[2] / largest});
    return out;
  }
  ADD_FAILURE() << csv << ": no worst satellite fault from " << t_gps;
  return {};
}

// The offset of a profile at t [s from the fault's start]: the latest entry at or before it.
double profileAt(const UnitProfile& p, double t, int column) {
  double v = 0.0;
  for (const auto& e : p.entries)
    if (e[0] <= t + 1e-6) v = e[static_cast<std::size_t>(column)];
  return v;
}

// --mode gnss --direction worst, steps, 0 and 20 m at 20-30 s of 40 s, 2 seeds: the satellite
// and profile injected are the probe's own reported worst satellite fault (its
// worst_directions.csv, scaled independently here), the observations carry exactly 20 m times
// that profile on that satellite (pseudorange, and the Doppler as range rate) and nothing else
// (against the probe's fault-free gnss/obs.rnx), and every count is the recount of epochs.csv.
TEST(SweepCommand, GnssWorstDirectionIsTheMonitorsAndCountsMatchARecount) {
  const fs::path out = scratch("sweep_gnss_worst");
  const json sweep = sweepJson("--mode gnss --direction worst --magnitudes 0,20 --seeds 1:3 --duration 40 "
                               "--fault-window 20:30 --p-hmi 1e-3 --keep-datasets --jobs 2",
                               out);
  expectWorstSweep(sweep, out, "gnss", "step-20", [&](const WorstRun& w) {
    const json& r = w.r;
    const double magnitude = w.magnitude, start_gps = w.start_gps, end_gps = w.end_gps;
    const std::string& seed = w.seed;
    const fs::path &probe_data = w.probe_data, &faulty_data = w.faulty_data;
    if (magnitude != 0.0) {
      const UnitProfile unit = probeUnitProfile(out / "runs" / "gnss" / "worst" / "probe" / seed / "worst_directions.csv", start_gps);
      ASSERT_GE(unit.entries.size(), 2u) << seed;
      const json& reported = r.at("worst_step");
      EXPECT_EQ(reported.at("satellite").get<std::string>(), unit.satellite);
      ASSERT_EQ(reported.at("unit_profile").size(), unit.entries.size());
      for (std::size_t i = 0; i < unit.entries.size(); ++i)
        for (std::size_t c = 0; c < 3; ++c)
          EXPECT_NEAR(reported.at("unit_profile")[i][c].get<double>(), unit.entries[i][c], 1e-8) << seed << " " << i;
      const auto faulty = imgiv::gnss::readRinexObservation((faulty_data / "gnss" / "obs.rnx").string());
      const auto clean = imgiv::gnss::readRinexObservation((probe_data / "gnss" / "obs.rnx").string());
      ASSERT_EQ(faulty.epochs.size(), clean.epochs.size());
      int offset_epochs = 0;
      for (std::size_t k = 0; k < faulty.epochs.size(); ++k) {
        const double t = faulty.epochs[k].time.gpsSeconds() - start_gps;
        const bool inside = t >= -1e-6 && t < end_gps - start_gps - 1e-6;
        for (const auto& so : faulty.epochs[k].satellites) {
          const auto* sc = clean.epochs[k].find(so.sat);
          ASSERT_NE(sc, nullptr);
          const bool bds = so.sat.system == imgiv::gnss::GnssSystem::kBeidou;
          const std::string code = bds ? "C2I" : "C1C", dcode = bds ? "D2I" : "D1C";
          const bool mine = so.sat.toString() == unit.satellite && inside;
          const double dp = so.find(code)->value - sc->find(code)->value;
          ASSERT_NEAR(dp, mine ? magnitude * profileAt(unit, t, 1) : 0.0, 6e-4) << so.sat.toString() << " t " << t;
          offset_epochs += mine && std::abs(dp) > 1e-2;
          if (so.sat.system == imgiv::gnss::GnssSystem::kGlonass) continue;  // FDMA: λ per channel
          const double lambda = 299792458.0 / (bds ? 1561.098e6 : 1575.42e6);
          const double drr = -lambda * (so.find(dcode)->value - sc->find(dcode)->value);
          ASSERT_NEAR(drr, mine ? magnitude * profileAt(unit, t, 2) : 0.0, 6e-4 * lambda) << so.sat.toString() << " t " << t;
        }
      }
      EXPECT_GT(offset_epochs, 10) << seed;  // the step's epochs of that satellite
    }
  });
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

}  // namespace

// The vision directions' fault files as the simulator reads them: one feature (the simulator's
// automatic choice of the longest track in the window), half of the feature ids, every feature;
// u and v, the magnitude, window and shape asked for. The subsets counted over 20 000 ids.
TEST(SweepDirections, VisionFaultFilesSelectOneHalfOrEveryFeature) {
  const fs::path dir = scratch("sweep_vision_directions");
  fs::create_directories(dir);
  const imgiv::tools::sweep::FaultWindowSpec window{60.0, 80.0, "ramp"};
  const std::vector<imgiv::tools::sweep::Direction> dirs = imgiv::tools::sweep::parseDirections("vision", "all");
  ASSERT_EQ(dirs.size(), 3u);
  for (const auto& d : dirs) {
    const fs::path file = dir / (std::string(d.name) + ".yaml");
    std::ofstream(file) << imgiv::tools::sweep::faultYaml(d, 5.0, 0.1, window);
    const imgiv::sim::FaultSchedule schedule = imgiv::sim::loadFaultFile(file.string());
    ASSERT_EQ(schedule.faults.size(), 1u) << d.name;
    const imgiv::sim::FaultSpec& f = schedule.faults[0];
    EXPECT_EQ(f.sensor, imgiv::sim::FaultSensor::kVision) << d.name;
    EXPECT_EQ(f.magnitude, 5.0) << d.name;
    EXPECT_EQ(f.start_s, 60.0) << d.name;
    EXPECT_EQ(f.end_s, 80.0) << d.name;
    EXPECT_EQ(f.shape, imgiv::sim::FaultShape::kRamp) << d.name;
    EXPECT_TRUE(f.axes[0] && f.axes[1]) << d.name;
    EXPECT_TRUE(f.feature_ids.empty()) << d.name;
    const std::string name = d.name;
    EXPECT_EQ(f.feature_count, name == "one" ? 1 : 0) << d.name;
    if (name == "one") continue;
    int applies = 0;
    for (std::int64_t id = 0; id < 20000; ++id) applies += f.appliesToFeature(id, 3);
    if (name == "every") EXPECT_EQ(applies, 20000);
    else EXPECT_NEAR(applies / 20000.0, 0.5, 0.02);
  }
  fs::remove_all(dir);
}
