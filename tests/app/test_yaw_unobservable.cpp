// Before the yaw is observable (the simulated sports field's 10 s standstill) the runner answers
// each epoch with imgiv's SPP and its RAIM bound, status degraded, reason "yaw unobservable";
// when the motion aligns the yaw the estimator's window takes over. The answer is checked
// against an SppSolver run by the test over the dataset's own files (same P_FA, P_HMI), the
// bound against the truth.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "csv_split.h"
#include "imgiv/app/dataset_runner.h"
#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/spp.h"
#include "../estimator/sim_dataset.h"

namespace imgiv::app {
namespace {
namespace fs = std::filesystem;

using imgiv::testing::csvColumns;
using imgiv::testing::csvHeaderLine;
using imgiv::testing::splitCsv;

// The SPP solution of every epoch of the dataset, by time, with the run's RAIM numbers.
std::map<long long, gnss::SppSolution> independentSpp(const fs::path& dir) {
  const gnss::NavigationData nav = gnss::readRinexNavigationFiles({(dir / "gnss/nav.rnx").string()});
  const gnss::ObservationData obs = gnss::readRinexObservation((dir / "gnss/obs.rnx").string());
  gnss::SppOptions o;
  o.raim.p_fa = 1e-5;   // IntegrityOptions::p_fa
  o.raim.p_hmi = 1e-7;  // the paper's P_HMI, per epoch
  gnss::SppSolver spp(nav, obs.header, o);
  std::map<long long, gnss::SppSolution> out;
  for (const auto& e : obs.epochs) out[std::llround(e.time.gpsSeconds() * 1e3)] = spp.solve(e);
  return out;
}

TEST(YawUnobservable, TheStandstillIsAnsweredBySppWithItsRaimBoundThenTheWindowTakesOver) {
  const std::string data = estimator::testing::simulatedDataset(40.0, false);
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.estimator.integrity.enabled = true;
  ro.dataset = data;
  ro.out_dir = (fs::path(data) / "run_yaw").string();
  const RunSummary s = runDataset(ro);
  ASSERT_TRUE(s.has_truth);

  const YAML::Node cfg = YAML::LoadFile((fs::path(data) / "config.yaml").string());
  const auto o = cfg["truth"]["origin_ecef_m"].as<std::vector<double>>();
  const Eigen::Vector3d origin(o[0], o[1], o[2]);
  const std::map<long long, gnss::SppSolution> spp = independentSpp(data);

  std::ifstream in(fs::path(ro.out_dir) / "epochs.csv");
  std::string line;
  line = csvHeaderLine(in);
  const std::vector<std::string> header = splitCsv(line);
  std::map<std::string, std::size_t> col = csvColumns(line);
  int held = 0, after = 0, held_after_window = 0, not_initialized = 0, bounded = 0;
  bool window = false;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = splitCsv(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    const std::string& status = f[col["status"]];
    const bool is_held = f[col["reason"]].find("yaw unobservable") != std::string::npos;
    not_initialized += status == "not_initialized";
    if (!is_held) {
      window = window || status == "ok";
      after += window;
      continue;
    }
    held_after_window += window;
    ++held;
    EXPECT_EQ(status, "degraded");
    const gnss::SppSolution& sol = spp.at(std::llround(std::stod(f[col["t_gps_s"]]) * 1e3));
    ASSERT_TRUE(sol.valid) << line;
    const Eigen::Vector3d enu = geodesy::ecefToEnu(sol.position_ecef, origin);
    EXPECT_NEAR(std::stod(f[col["e"]]), enu.x(), 1e-3);
    EXPECT_NEAR(std::stod(f[col["n"]]), enu.y(), 1e-3);
    EXPECT_NEAR(std::stod(f[col["u"]]), enu.z(), 1e-3);
    EXPECT_NEAR(std::stod(f[col["hpeb"]]), sol.hpl, 1e-3 * sol.hpl);
    EXPECT_NEAR(std::stod(f[col["sigma_e"]]), std::sqrt(sol.covariance_enu(0, 0)), 1e-4);
    EXPECT_EQ(f[col["available"]] == "1", sol.hpl <= 6.0);
    // The error against the truth, recomputed from the truth columns.
    const double hpe = std::hypot(enu.x() - std::stod(f[col["truth_e"]]), enu.y() - std::stod(f[col["truth_n"]]));
    bounded += hpe <= sol.hpl;
  }
  std::cout << held << " epochs answered by the SPP, " << after << " by the window; HPE <= HPEB on " << bounded << "\n";
  EXPECT_GE(held, 9);  // the 10 s standstill at 1 Hz at least
  EXPECT_EQ(held, s.yaw_unobservable_epochs);
  EXPECT_EQ(held_after_window, 0) << "the window, once started, answers every epoch";
  EXPECT_GT(after, 50);
  EXPECT_EQ(not_initialized, 0);
  EXPECT_EQ(bounded, held);
  // Their accounting is apart from the fused monitor's.
  EXPECT_EQ(s.yaw_unobservable_integrity.integrity_epochs, held);
  EXPECT_EQ(s.yaw_unobservable.epochs, held);
  EXPECT_GT(s.init_time_s, 9.9);
  fs::remove_all(ro.out_dir);
}

// With --hold-yaw the standstill is the estimator's yaw-held window's (degraded, its fused bound
// with ψ's σ in it), and the aligned window takes over when the motion aligns the yaw: no epoch
// with a finite bound has a horizontal error above it, before, at and after the switch.
TEST(YawUnobservable, WithTheYawHeldTheStandstillIsFusedAndTheBoundCoversTheSwitch) {
  const std::string data = estimator::testing::simulatedDataset(40.0, false);
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;
  ro.estimator.integrity.enabled = true;
  ro.estimator.hold_yaw_before_alignment = true;
  ro.dataset = data;
  struct Row {
    double t, hpe, hpeb;
    bool held, ok;
  };
  std::vector<Row> rows;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!truth || !r.has_position) return;
    const bool held = r.reason.rfind(estimator::kYawHeldReason, 0) == 0;
    rows.push_back({r.t_s, (r.position_enu - *truth).head<2>().norm(), r.integrity.hpeb, held,
                    r.status == estimator::EpochStatus::kOk});
  };
  const RunSummary s = runDataset(ro);
  int held = 0, switch_at = -1, bounded = 0, covered = 0, held_bounded = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    held += rows[i].held;
    if (switch_at < 0 && rows[i].ok) switch_at = static_cast<int>(i);
    if (switch_at >= 0) {
      EXPECT_FALSE(rows[i].held) << "yaw held again at " << rows[i].t;
    }
    if (!std::isfinite(rows[i].hpeb)) continue;
    ++bounded;
    held_bounded += rows[i].held;
    covered += rows[i].hpe <= rows[i].hpeb;
    EXPECT_LE(rows[i].hpe, rows[i].hpeb) << "at " << rows[i].t << (rows[i].held ? " (yaw held)" : "");
  }
  std::cout << held << " yaw-held epochs, aligned from row " << switch_at << "; HPE <= HPEB on " << covered << " of "
            << bounded << " bounded (" << held_bounded << " held)\n";
  EXPECT_GE(held, 7);  // the 10 s standstill at 1 Hz, less the levelling's first second and the SPP's
  EXPECT_EQ(s.yaw_held_epochs, held);
  ASSERT_GT(switch_at, 0);
  EXPECT_TRUE(rows[switch_at - 1].held) << "the aligned window follows the yaw-held one";
  // The switch: the held bound before it and the aligned bound after it are finite.
  EXPECT_TRUE(std::isfinite(rows[switch_at].hpeb));
  EXPECT_GT(s.init_time_s, 9.9) << "the initialization time is the alignment's";
  // Most held keyframes have no finite bound (an IMU fault is not bounded standing still), but
  // some do, and so do the aligned keyframes.
  EXPECT_GE(held_bounded, 1);
  EXPECT_GT(bounded - held_bounded, 5);
}

}  // namespace
}  // namespace imgiv::app
