// imgiv montecarlo and imgiv table run as a user runs them (the imgiv binary, a few seeds of a
// short sports field), checked against an independent recount of HPE > HPEB and of the
// availability from the epochs.csv files they wrote, and the Clopper-Pearson bound against
// Boost.Math computed another way (the incomplete-beta inverse, and the defining binomial tail).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>


#include <boost/math/distributions/binomial.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_test_support.h"
#include "csv_split.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using imgiv::testing::csvColumns;
using imgiv::testing::csvHeaderLine;
using imgiv::testing::splitCsv;

struct ValidationRecount {
  long long epochs = 0, misleading = 0, misleading_available = 0, available = 0, misleading_paper = 0,
            available_paper = 0;
  double hpeb_sum = 0;
  long long hpeb_n = 0;
  double hpe_max = 0;
  // The largest horizontal distance to the linearized optimum named by a "solve not converged:
  // the position is X m (H), ..." reason (written when the pending step passes 1 cm).
  double pending_h_max = 0;
  // Every keyframe after the start (evaluated or not; a failed one too): the availability's
  // denominator, and of them the available ones.
  long long integrity_epochs = 0, available_all = 0, available_paper_all = 0;
};

double number(const std::string& s) {
  if (s == "inf") return INFINITY;
  return std::stod(s);
}

// Epochs with an integrity evaluation and a truth (HPE): HPE > HPEB counted from the columns.
ValidationRecount recount(const fs::path& csv) {
  std::ifstream in(csv);
  EXPECT_TRUE(in.good()) << csv;
  std::string line;
  line = csvHeaderLine(in);
  const std::vector<std::string> header = splitCsv(line);
  std::map<std::string, std::size_t> col = csvColumns(line);
  for (const char* c : {"integrity_evaluated", "hpe", "hpeb", "available"}) EXPECT_TRUE(col.count(c)) << c;
  const bool paper = col.count("hpeb_paper") > 0;
  ValidationRecount r;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = splitCsv(line);
    if (f.size() != header.size()) {
      ADD_FAILURE() << csv << ": row with " << f.size() << " fields, header " << header.size();
      continue;
    }
    const std::string& status = f[col["status"]];
    // Before the yaw is aligned the SPP answers (summary.json's yaw_unobservable, not the monitor's).
    if (f[col["reason"]].find("yaw unobservable") != std::string::npos) continue;
    if (status != "not_initialized" && (f[col["keyframe"]] != "0" || status == "failed" || f[col["integrity_evaluated"]] == "1")) {
      ++r.integrity_epochs;
      r.available_all += f[col["integrity_evaluated"]] == "1" && f[col["available"]] == "1";
      r.available_paper_all += paper && f[col["integrity_evaluated"]] == "1" && f[col["available_paper"]] == "1";
    }
    if (f[col["integrity_evaluated"]] != "1" || f[col["hpe"]].empty()) continue;
    const double hpe = number(f[col["hpe"]]), hpeb = number(f[col["hpeb"]]);
    ++r.epochs;
    r.hpe_max = std::max(r.hpe_max, hpe);
    if (col.count("integrity_reason")) {
      const std::string& reason = f[col["integrity_reason"]];
      const std::size_t at = reason.find("the position is ");
      if (reason.find("not converged") != std::string::npos && at != std::string::npos)
        r.pending_h_max = std::max(r.pending_h_max, std::stod(reason.substr(at + 16)));
    }
    r.misleading += hpe > hpeb;
    r.available += f[col["available"]] == "1";
    r.misleading_available += hpe > hpeb && f[col["available"]] == "1";
    if (std::isfinite(hpeb)) {
      r.hpeb_sum += hpeb;
      ++r.hpeb_n;
    }
    if (paper && !f[col["hpeb_paper"]].empty()) {
      r.misleading_paper += hpe > number(f[col["hpeb_paper"]]);
      r.available_paper += f[col["available_paper"]] == "1";
    }
  }
  return r;
}

using imgiv::testing::imgiv;
using imgiv::testing::scratch;

// Two seeds of a 40 s run of two modes, detection only (so that the IMU step, not excluded,
// can drive the solution away and give epochs with HPE > HPEB to count), at the command's
// testable risk. Every per-seed and per-mode count must equal the recount from epochs.csv,
// and the bound must be Boost's beta quantile of the recount.
TEST(MonteCarloCommand, CountsAndBoundMatchAnIndependentRecount) {
  const fs::path out = scratch("montecarlo");
  ASSERT_EQ(imgiv("montecarlo --seeds 1:3 --duration 40 --modes gnss,imu --no-exclusion --jobs 2 --out " + out.string(),
                  out.string() + ".log"),
            0)
      << std::ifstream(out.string() + ".log").rdbuf();
  const json pt = json::parse(std::ifstream(out / "montecarlo.json"));
  const double risk = pt.at("config").at("allocated_horizontal_risk").get<double>();
  EXPECT_DOUBLE_EQ(risk, 0.5 * 1e-3);  // horizontal half of P_HMI = 1e-3 (the paper's split)
  std::map<std::string, ValidationRecount> per_mode;
  int seeds = 0;
  for (const json& r : pt.at("per_seed")) {
    ++seeds;
    const std::string run_out = r.at("out").get<std::string>(), mode = r.at("mode").get<std::string>();
    const ValidationRecount c = recount(fs::path(run_out) / "epochs.csv");
    EXPECT_GT(c.epochs, 30) << run_out;
    EXPECT_EQ(r.at("epochs").get<long long>(), c.epochs);
    EXPECT_EQ(r.at("misleading").get<long long>(), c.misleading);
    EXPECT_EQ(r.at("available").get<long long>(), c.available);
    EXPECT_EQ(r.at("misleading_available").get<long long>(), c.misleading_available);
    EXPECT_EQ(r.at("faults").get<int>(), mode == "imu" ? 2 : 1);  // accelerometer + gyroscope
    ValidationRecount& m = per_mode[mode];
    m.epochs += c.epochs;
    m.misleading += c.misleading;
  }
  EXPECT_EQ(seeds, 4);
  int modes = 0;
  for (const json& m : pt.at("modes")) {
    ++modes;
    const std::string mode = m.at("mode").get<std::string>();
    const ValidationRecount& c = per_mode.at(mode);
    const long long n = m.at("epochs").get<long long>(), x = m.at("misleading").get<long long>();
    EXPECT_EQ(n, c.epochs);
    EXPECT_EQ(x, c.misleading);
    const double rate = static_cast<double>(c.misleading) / static_cast<double>(c.epochs);
    EXPECT_DOUBLE_EQ(m.at("rate").get<double>(), rate);  // the JSON keeps every digit
    // One-sided 95 % Clopper-Pearson: the p with P(X ≤ x | n, p) = 0.05.
    const double upper = boost::math::ibeta_inv(static_cast<double>(c.misleading + 1),
                                                static_cast<double>(c.epochs - c.misleading), 0.95);
    EXPECT_NEAR(m.at("upper_bound").get<double>(), upper, 1e-8 * upper);
    const boost::math::binomial_distribution<> at_bound(static_cast<double>(n), upper);
    EXPECT_NEAR(boost::math::cdf(at_bound, static_cast<double>(x)), 0.05, 1e-6);
    EXPECT_EQ(m.at("pass").get<bool>(), upper <= risk);
    std::cout << mode << ": " << x << " of " << n << " epochs HPE > HPEB, bound " << upper << "\n";
  }
  EXPECT_EQ(modes, 2);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

// --merge on two hand-written shards: the totals are the sums of the shards' seeds, a seed's
// numbers come back with every digit, an undefined mean (null) stays null, and a seed that is in
// two shards is refused.
TEST(MonteCarloCommand, MergeSumsTheShardsAndKeepsNullAndEveryDigit) {
  const fs::path out = scratch("montecarlo_merge");
  fs::create_directories(out);
  json shard = {{"config",
                 {{"duration_s", 40.0}, {"p_hmi", 1e-3}, {"p_md", 1e-2}, {"p_fa", 1e-5}, {"unallocated_budget", 5e-5},
                  {"horizontal_fraction", 0.5}, {"subtract_unallocated", false}, {"exclusion", true},
                  {"confidence", 0.95}, {"allocated_horizontal_risk", 5e-4}}},
                {"modes", json::array()}};
  auto seed = [](int s, long long epochs, long long misleading) {
    return json{{"mode", "gnss"}, {"seed", s}, {"epochs", epochs}, {"misleading", misleading},
                {"misleading_available", 0}, {"hazardous", 0}, {"available", epochs}, {"faults", 1},
                {"faults_detected", 1}, {"hpeb_mean_m", nullptr}, {"hpe_mean_m", 0.1234567890123457},
                {"wall_time_s", 3.5}, {"out", "runs/gnss/seed-" + std::to_string(s)}};
  };
  shard["per_seed"] = json::array({seed(1, 80, 1)});
  std::ofstream(out / "a.json") << shard.dump();
  shard["per_seed"] = json::array({seed(2, 120, 3)});
  std::ofstream(out / "b.json") << shard.dump();
  const std::string shards = (out / "a.json").string() + " " + (out / "b.json").string();
  ASSERT_EQ(imgiv("montecarlo --merge " + shards + " --out " + (out / "merged").string(), out / "log"), 0)
      << std::ifstream(out / "log").rdbuf();
  const json merged = json::parse(std::ifstream(out / "merged" / "montecarlo.json"));
  const json& mode = merged.at("modes").at(0);
  EXPECT_EQ(mode.at("seeds").get<int>(), 2);
  EXPECT_EQ(mode.at("epochs").get<long long>(), 200);
  EXPECT_EQ(mode.at("misleading").get<long long>(), 4);
  EXPECT_EQ(mode.at("rate").get<double>(), 4.0 / 200.0);
  const json& first = merged.at("per_seed").at(0);
  EXPECT_TRUE(first.at("hpeb_mean_m").is_null());
  EXPECT_EQ(first.at("hpe_mean_m").get<double>(), 0.1234567890123457);
  EXPECT_EQ(first.at("out").get<std::string>(), "runs/gnss/seed-1");
  EXPECT_NE(imgiv("montecarlo --merge " + shards + " " + (out / "a.json").string() + " --out " +
                      (out / "twice").string(),
                  out / "log"),
            0);
  fs::remove_all(out);
}

// A seed that stalls the solve unless far landmarks are dropped (vision+imu, 120 s, faults
// 60–80 s, with exclusion): the 5 px bias on every feature drives landmarks to infinity, and
// every LM trial then makes one of them unevaluable. The estimator drops a landmark past
// CameraOptions::drop_depth_m and solves the window again (Estimator::optimizeWindow); without
// that the window stays far from its optimum and 97 of 254 epochs have HPE > HPEB. Counted from
// the run's epochs.csv against the truth: none, no solve stops more than 0.1 m from its optimum
// (the "not converged" reason; up to 58 m without the drop) and the largest horizontal error
// stays under the 6 m alert limit (48 m without it).
TEST(MonteCarloCommand, TheSeedThatStalledTheVisionImuSolveIsBounded) {
  const fs::path out = scratch("montecarlo_stall");
  ASSERT_EQ(imgiv("montecarlo --seeds 23:24 --modes vision+imu --out " + out.string(), out.string() + ".log"), 0)
      << std::ifstream(out.string() + ".log").rdbuf();
  const fs::path csv = out / "runs" / "vision+imu" / "seed-23" / "epochs.csv";
  const ValidationRecount c = recount(csv);
  EXPECT_GT(c.epochs, 200);
  EXPECT_EQ(c.misleading, 0);
  std::cout << "seed 23 vision+imu: " << c.misleading << " of " << c.epochs << " epochs HPE > HPEB, largest pending step "
            << c.pending_h_max << " m, max HPE " << c.hpe_max << " m\n";
  EXPECT_LT(c.pending_h_max, 0.1);  // 58 m without the far-landmark drop, 8 mm with it
  EXPECT_LT(c.hpe_max, 6.0);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

// Table I on one mode (a 40 s run with the GNSS step): table.json's misleading counts,
// availabilities and mean HPEB of both PEB variants equal the recount from each run's epochs.csv,
// and the paper's Table I numbers for the mode are the ones printed beside ours.
TEST(TableCommand, JsonMatchesTheRunsEpochsCsv) {
  const fs::path out = scratch("table");
  ASSERT_EQ(imgiv("table --modes gnss --duration 40 --jobs 2 --out " + out.string(), out.string() + ".log"), 0)
      << std::ifstream(out.string() + ".log").rdbuf();
  const json pt = json::parse(std::ifstream(out / "table.json"));
  EXPECT_EQ(pt.at("schedule").get<std::string>(), "short");
  const json& paper = pt.at("paper").at(0);
  EXPECT_EQ(paper.at("mode").get<std::string>(), "gnss");
  EXPECT_DOUBLE_EQ(paper.at("avg_error_m").get<double>(), 0.65);  // Table I, GNSS column
  EXPECT_DOUBLE_EQ(paper.at("avg_peb_m").get<double>(), 3.50);
  int runs = 0;
  for (const json& r : pt.at("runs")) {
    ++runs;
    const ValidationRecount c = recount(fs::path(r.at("out").get<std::string>()) / "epochs.csv");
    ASSERT_GT(c.epochs, 30);
    const json &fused = r.at("fused"), &paper_variant = r.at("paper_variant");
    EXPECT_EQ(r.at("evaluated_epochs").get<long long>(), c.epochs);
    EXPECT_EQ(fused.at("misleading").get<long long>(), c.misleading);
    EXPECT_EQ(fused.at("misleading_available").get<long long>(), c.misleading_available);
    EXPECT_EQ(paper_variant.at("misleading").get<long long>(), c.misleading_paper);
    // Availability over every keyframe after the start, evaluated or not.
    EXPECT_EQ(r.at("integrity_epochs").get<long long>(), c.integrity_epochs);
    EXPECT_NEAR(fused.at("availability").get<double>(), static_cast<double>(c.available_all) / c.integrity_epochs, 1e-9);
    EXPECT_NEAR(paper_variant.at("availability").get<double>(),
                static_cast<double>(c.available_paper_all) / c.integrity_epochs, 1e-9);
    EXPECT_NEAR(fused.at("hpeb_mean_m").get<double>(), c.hpeb_sum / static_cast<double>(c.hpeb_n), 1e-6);
    // The GNSS step is in the run and was looked for.
    ASSERT_EQ(r.at("faults").size(), 1u);
    EXPECT_NEAR(r.at("faults").at(0).at("start_s").get<double>(), 20.0, 1e-6);
  }
  EXPECT_EQ(runs, 2);  // with and without exclusion
  // With the default GNSS test over the whole window the paper variant's availability is a note,
  // not a check (the paper's configuration tests 5 keyframes); every other check is held.
  int notes = 0;
  for (const json& c : pt.at("checks")) {
    const std::string what = c.at("check").get<std::string>();
    const bool papers_availability = what.find("availability") != std::string::npos && what.find("paper variant") != std::string::npos;
    EXPECT_EQ(c.at("checked").get<bool>(), !papers_availability) << what;
    notes += !c.at("checked").get<bool>();
  }
  EXPECT_EQ(notes, 1);
  std::ifstream md(out / "table.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("| gnss | GĪV̄ | 0.65 |"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("* NOTE availability >= 99 % after exclusion at AL 6 m, paper variant"), std::string::npos);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

}  // namespace
