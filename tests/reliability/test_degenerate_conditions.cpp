// Degenerate conditions on a 36 s simulated sports field with camera (seed 1):
// each condition injected at 20-25 s through the runner's taps (the estimator's add* API in
// feed order) or by editing the dataset. For each, degenerate_scenario.h's checks: the run
// ends without an exception, every GNSS epoch of obs.rnx has its EpochResult and epochs.csv
// row, no finite HPEB is below the true horizontal error at any epoch (truth of the
// simulator), and from 30 s on the keyframes are ok again with integrity available; here, the
// epochs of the condition are not ok, say what happened, and have no finite PEB.
#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "degenerate_scenario.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_navigation_writer.h"
#include "imgiv/sim/simulator.h"

namespace imgiv::reliability {
namespace {

using namespace testing;
using estimator::FeatureObservation;
using app::RunOptions;
using factors::ImuSample;
using factors::SatelliteMeasurement;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool in(double t_rel, double a, double b) { return t_rel >= a - 1e-6 && t_rel < b - 1e-6; }

// The first keyframe at or after t (scenario seconds).
double firstKeyframe(const ScenarioRun& r, double t) {
  for (const Row& w : r.rows)
    if (w.r.keyframe && w.t_rel >= t - 1e-6) return w.t_rel;
  return NAN;
}

TEST(DegenerateConditions, GnssOutageFromTheFaultYaml) {
  // The simulator's outage fault (every satellite removed, epochs kept): obs.rnx has the epochs
  // with no satellite, the estimator goes on with IMU + vision, degraded. The PEB is withheld
  // while the test window still holds GNSS rows from before the outage; once it holds none, the
  // keyframes have the bound of the IMU and vision modes alone (no GNSS mode), and no finite
  // bound is below the error (expectCommon).
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("imgiv_reliability_outage_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "faults.yaml") << "faults:\n  - {sensor: gnss, observable: outage, start: " << kConditionStart
                                     << ", end: " << kConditionEnd << "}\n";
  sim::SimulationOptions o;
  o.duration_s = kDuration;
  o.seed = 1;
  o.faults = (dir / "faults.yaml").string();
  sim::writeDataset(sim::runSimulation(o), (dir / "data").string());
  const ScenarioRun r = runScenario(RunOptions{}, (dir / "data").string());
  print(r, 19.0, 27.0);
  expectCommon(r);
  const double kf = firstKeyframe(r, kConditionStart);
  EXPECT_LT(kf, kConditionStart + 0.6);
  int withheld = 0, without_gnss = 0;
  for (const Row& w : r.rows) {
    if (w.t_rel < kf || w.t_rel >= kConditionEnd) continue;
    EXPECT_NE(w.r.status, estimator::EpochStatus::kOk) << "at " << w.t_rel << " s";
    EXPECT_TRUE(contains(w.r.reason, "few satellites (0)")) << "at " << w.t_rel << " s: " << w.r.reason;
    if (!w.r.keyframe) continue;
    const bool gnss_modes_absent = w.r.integrity.num_satellites == 0;
    EXPECT_EQ(pebFinite(w.r), gnss_modes_absent) << "at " << w.t_rel << " s: HPEB " << w.r.integrity.hpeb;
    withheld += !gnss_modes_absent;
    without_gnss += gnss_modes_absent;
    if (!gnss_modes_absent) continue;
    for (const auto& m : w.r.integrity.modes)
      EXPECT_EQ(m.mode.find('G'), std::string::npos) << "at " << w.t_rel << " s: " << m.mode;
  }
  EXPECT_GT(withheld, 0);
  EXPECT_GT(without_gnss, 0);
  const auto [zero, others] = count(r, kConditionStart, kConditionEnd, [](const Row& w) { return w.r.satellites == 0; });
  EXPECT_EQ(zero, 50);
  EXPECT_EQ(others, 0);
  fs::remove_all(dir);
}

TEST(DegenerateConditions, FewerThanFourSatellites) {
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.gnss_filter = [&](double& t, std::vector<SatelliteMeasurement>& m) {
    if (in(t - t0, kConditionStart, kConditionEnd) && m.size() > 3) m.resize(3);
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.0, 27.0);
  expectCommon(r);
  expectReported(r, firstKeyframe(r, kConditionStart), kConditionEnd, "few satellites (3)");
}

TEST(DegenerateConditions, OneConstellationOnly) {
  // GPS only for the whole run: initialization and the window on one receiver clock; the other
  // clock states are held by their process model alone. Where the GPS satellites are fewer
  // than min_satellites the epoch says so; every finite PEB bounds the error. With the 7 GPS
  // satellites of seed 1 the HPEB (≈ 7.5 m) exceeds the 6 m alert limit: integrity is
  // evaluated with a finite bound but not available, which is the right answer.
  const std::string data = dataset();
  RunOptions ro;
  int max_sats = 0;
  ro.gnss_filter = [&](double&, std::vector<SatelliteMeasurement>& m) {
    std::erase_if(m, [](const SatelliteMeasurement& s) { return s.system != 0; });
    max_sats = std::max(max_sats, static_cast<int>(m.size()));
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 14.0, 36.0);
  EXPECT_GE(max_sats, 4);
  EXPECT_GT(r.summary.init_time_s, 9.9);
  EXPECT_LT(r.summary.init_time_s, 20.0);
  EXPECT_EQ(r.summary.failed, 0);
  for (const Row& w : r.rows) {
    if (w.r.status == estimator::EpochStatus::kDegraded) {
      // Before the yaw is aligned, the SPP's answer (app/src/yaw_unobservable_solution.h).
      EXPECT_TRUE(contains(w.r.reason, "few satellites") || contains(w.r.reason, "yaw unobservable"))
          << w.t_rel << ": " << w.r.reason;
    }
  }
  expectCommon(r, 0, max_sats >= 6, false);
  const auto [finite, not_finite] = count(r, 20.0, kDuration, [](const Row& w) { return !w.r.keyframe || pebFinite(w.r); });
  EXPECT_GT(finite, 9 * not_finite) << "keyframes without a finite PEB from 20 s: " << not_finite;
}

TEST(DegenerateConditions, CameraBlackout) {
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.features_filter = [&](double& t, std::vector<FeatureObservation>&) {
    return !in(t - t0, kConditionStart, kConditionEnd);
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.0, 27.0);
  expectCommon(r);
  expectReported(r, firstKeyframe(r, kConditionStart), kConditionEnd, "camera: no frame at the keyframe");
}

TEST(DegenerateConditions, AllFeaturesLost) {
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.features_filter = [&](double& t, std::vector<FeatureObservation>& f) {
    if (in(t - t0, kConditionStart, kConditionEnd)) f.clear();
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.0, 27.0);
  expectCommon(r);
  expectReported(r, firstKeyframe(r, kConditionStart), kConditionEnd, "camera: no feature in the keyframe's frame");
}

TEST(DegenerateConditions, ImuMissingForHalfASecond) {
  // While the IMU is missing the epochs cannot be propagated: failed, "IMU does not cover";
  // the keyframe after the gap integrates across it, degraded, "IMU gap of 0.50 s".
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.imu_filter = [&](ImuSample& s) { return !in(s.t_s - t0, kConditionStart, kConditionStart + 0.5); };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.0, 23.0);
  expectCommon(r);
  expectReported(r, kConditionStart + 0.01, kConditionStart + 0.5, "IMU does not cover");
  const double kf = firstKeyframe(r, kConditionStart + 0.5);
  EXPECT_LT(kf, kConditionStart + 1.1);
  expectReported(r, kConditionStart + 0.5, kf + 0.01, "IMU gap of 0.50");
}

TEST(DegenerateConditions, TimestampGoingBackwards) {
  // One IMU sample 50 ms back just after 20 s, the GNSS epoch of 22 s 0.35 s back, the camera frame of
  // 24 s 0.2 s back: the sample and the frame are dropped, the epoch rejected (failed).
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  bool imu_done = false, frame_done = false;
  ro.imu_filter = [&](ImuSample& s) {
    if (!imu_done && s.t_s - t0 >= 20.02) { s.t_s -= 0.05; imu_done = true; }
    return true;
  };
  ro.gnss_filter = [&](double& t, std::vector<SatelliteMeasurement>&) {
    if (std::fabs(t - t0 - 22.0) < 1e-3) t -= 0.35;
    return true;
  };
  ro.features_filter = [&](double& t, std::vector<FeatureObservation>&) {
    if (!frame_done && t - t0 >= 24.0) { t -= 0.2; frame_done = true; }
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.5, 25.5);
  expectCommon(r);
  const Row* imu = firstWith(r, 20.0, "IMU sample with a time going backwards dropped");
  ASSERT_NE(imu, nullptr);
  EXPECT_LT(imu->t_rel, 20.11);
  expectReported(r, imu->t_rel, imu->t_rel + 0.01, "IMU sample with a time going backwards");
  const Row* gnss = firstWith(r, 21.6, "input rejected: epoch time going backwards by 0.250 s");
  ASSERT_NE(gnss, nullptr);
  EXPECT_EQ(gnss->r.status, estimator::EpochStatus::kFailed);
  EXPECT_FALSE(gnss->r.has_position);
  EXPECT_NEAR(gnss->t_rel, 21.65, 1e-3);
  const Row* frame = firstWith(r, 24.0, "camera frame with a time going backwards dropped");
  ASSERT_NE(frame, nullptr);
  EXPECT_LT(frame->t_rel, 24.11);
  expectReported(r, frame->t_rel, frame->t_rel + 0.01, "camera frame");
  // Between them the epochs are ok again.
}

TEST(DegenerateConditions, DuplicateTimestamps) {
  // The IMU sample after 20 s, the GNSS epoch of 22 s and the frame after 24 s carry the time
  // of their predecessor; 23-23.5 s, a satellite's measurement comes twice in its epoch.
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  double last_imu = kNaN, last_gnss = kNaN, last_frame = kNaN;
  bool imu_done = false, frame_done = false;
  ro.imu_filter = [&](ImuSample& s) {
    if (!imu_done && s.t_s - t0 >= 20.02) { s.t_s = last_imu; imu_done = true; }
    last_imu = s.t_s;
    return true;
  };
  ro.gnss_filter = [&](double& t, std::vector<SatelliteMeasurement>& m) {
    if (std::fabs(t - t0 - 22.0) < 1e-3) t = last_gnss;
    last_gnss = t;
    if (in(t - t0, 23.0, 23.5) && !m.empty()) m.push_back(m.front());  // a satellite twice
    return true;
  };
  ro.features_filter = [&](double& t, std::vector<FeatureObservation>&) {
    if (!frame_done && t - t0 >= 24.0) { t = last_frame; frame_done = true; }
    last_frame = t;
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.5, 25.5);
  expectCommon(r);
  const Row* imu = firstWith(r, 20.0, "IMU sample with a duplicate time dropped");
  ASSERT_NE(imu, nullptr);
  EXPECT_LT(imu->t_rel, 20.11);
  expectReported(r, imu->t_rel, imu->t_rel + 0.01, "IMU sample with a duplicate time");
  const Row* gnss = firstWith(r, 21.85, "input rejected: duplicate epoch time");
  ASSERT_NE(gnss, nullptr);
  EXPECT_EQ(gnss->r.status, estimator::EpochStatus::kFailed);
  EXPECT_NEAR(gnss->t_rel, 21.9, 1e-3);
  const Row* frame = firstWith(r, 24.0, "camera frame with a duplicate time dropped");
  ASSERT_NE(frame, nullptr);
  EXPECT_LT(frame->t_rel, 24.11);
  // A satellite twice in one epoch (before the checks: Values::insert threw on its second
  // multipath state, out of addGnss, with the keyframe half built).
  expectReported(r, 23.0, 23.5, "1 repeated satellite(s) in the epoch dropped");
}

TEST(DegenerateConditions, NonFiniteValuesInEveryInput) {
  // 20.02 s: an accelerometer NaN; 20.52 s: a gyroscope +inf (samples inside a GNSS interval:
  // one dropped at an epoch's time leaves that epoch without IMU, failed); 21-22 s: NaN pseudorange of one
  // satellite; 22-23 s: infinite Doppler of one satellite; 23-24 s: NaN coordinates of half of
  // the features. The estimator drops what is not finite and says so.
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  bool acc_done = false, gyr_done = false;
  ro.imu_filter = [&](ImuSample& s) {
    if (!acc_done && s.t_s - t0 >= 20.02) { s.acc.x() = kNaN; acc_done = true; }
    if (!gyr_done && s.t_s - t0 >= 20.52) { s.gyr.z() = kInf; gyr_done = true; }
    return true;
  };
  ro.gnss_filter = [&](double& t, std::vector<SatelliteMeasurement>& m) {
    if (m.empty()) return true;
    if (in(t - t0, 21.0, 22.0)) m[0].pseudorange_m = kNaN;
    if (in(t - t0, 22.0, 23.0)) {
      for (auto& s : m)
        if (s.has_doppler) { s.range_rate_mps = kInf; break; }
    }
    return true;
  };
  ro.features_filter = [&](double& t, std::vector<FeatureObservation>& f) {
    if (in(t - t0, 23.0, 24.0))
      for (std::size_t i = 0; i < f.size(); i += 2) f[i].point.x() = kNaN;
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.5, 24.5);
  expectCommon(r);
  const Row* acc = firstWith(r, 20.0, "IMU sample with a non-finite value dropped");
  ASSERT_NE(acc, nullptr);
  EXPECT_LT(acc->t_rel, 20.11);
  const Row* gyr = firstWith(r, 20.5, "IMU sample with a non-finite value dropped");
  ASSERT_NE(gyr, nullptr);
  EXPECT_LT(gyr->t_rel, 20.61);
  expectReported(r, 21.0, 22.0, "1 pseudorange(s) with a non-finite or invalid value dropped");
  expectReported(r, 22.0, 23.0, "1 Doppler(s) with a non-finite or invalid value not used");
  const Row* feat = firstWith(r, 23.0, "feature observation with a non-finite coordinate not used");
  ASSERT_NE(feat, nullptr);
  EXPECT_LT(feat->t_rel, 23.11);
  expectReported(r, firstKeyframe(r, 23.0), 24.0, "feature observation with a non-finite coordinate");
}

TEST(DegenerateConditions, SatelliteWithoutEphemeris) {
  // The dataset's nav.rnx without the records of one GPS satellite observed in every epoch:
  // the builder leaves it out, the reason of every epoch names it; as it is never used, the
  // status stays ok and integrity available (its PEB covers the satellites in use).
  namespace fs = std::filesystem;
  const fs::path src = dataset();
  const fs::path data = src.string() + "_no_ephemeris";
  fs::remove_all(data);
  fs::copy(src, data, fs::copy_options::recursive);
  const gnss::ObservationData obs = gnss::readRinexObservation((data / "gnss/obs.rnx").string());
  std::optional<gnss::SatelliteId> gone;
  for (const auto& so : obs.epochs.front().satellites) {
    if (so.sat.system != gnss::GnssSystem::kGps) continue;
    bool everywhere = true;
    for (const auto& e : obs.epochs) everywhere = everywhere && e.find(so.sat) != nullptr;
    if (everywhere) { gone = so.sat; break; }
  }
  ASSERT_TRUE(gone);
  const gnss::NavigationData nav = gnss::readRinexNavigationFiles({(data / "gnss/nav.rnx").string()});
  gnss::NavigationData cut;
  for (const auto& [sat, list] : nav.kepler())
    if (sat != *gone)
      for (const auto& e : list) cut.add(e);
  for (const auto& [sat, list] : nav.glonass())
    for (const auto& e : list) cut.add(e);
  cut.gps_klobuchar = nav.gps_klobuchar;
  cut.beidou_klobuchar = nav.beidou_klobuchar;
  cut.galileo_nequick = nav.galileo_nequick;
  cut.leap_seconds = nav.leap_seconds;
  cut.finalize();
  gnss::writeRinexNavigationFile((data / "gnss/nav.rnx").string(), cut);
  const ScenarioRun r = runScenario(RunOptions{}, data.string());
  print(r, 20.0, 21.0);
  expectCommon(r);
  for (const Row& w : r.rows)
    EXPECT_TRUE(contains(w.r.reason, "no ephemeris for " + gone->toString())) << w.t_rel << ": " << w.r.reason;
  const auto [ok, other] = count(r, 15.0, kDuration, [](const Row& w) { return w.r.status == estimator::EpochStatus::kOk; });
  EXPECT_EQ(other, 0);
  EXPECT_GT(ok, 100);
  fs::remove_all(data);
}

TEST(DegenerateConditions, ReceiverClockJumpOfOneMillisecond) {
  // From 20 s every pseudorange carries c · 1 ms more (a receiver steering its clock by 1 ms;
  // range rates unchanged): detected once against the window's predicted clock, repaired by
  // exactly 1 ms, and the epochs after it are ok with the error of before.
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.gnss_filter = [&](double& t, std::vector<SatelliteMeasurement>& m) {
    if (t - t0 >= kConditionStart - 1e-6)
      for (auto& s : m) s.pseudorange_m += 299792458.0 * 1e-3;
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.5, 21.0);
  expectCommon(r);
  const Row* jump = firstWith(r, kConditionStart, "receiver clock jump of 1.0000 ms repaired (1 ms)");
  ASSERT_NE(jump, nullptr);
  EXPECT_NEAR(jump->t_rel, kConditionStart, 1e-3);
  expectReported(r, kConditionStart, kConditionStart + 0.01, "receiver clock jump");
  const auto [jumps, others] = count(r, 0.0, kDuration, [](const Row& w) {
    return contains(w.r.reason, "clock jump") && !contains(w.r.reason, "between keyframes");
  });
  EXPECT_EQ(jumps, 1);  // between-keyframe epochs repeat their keyframe's reason
  EXPECT_EQ(firstWith(r, kConditionStart + 0.6, "clock jump"), nullptr);
  double worst = 0;
  for (const Row& w : r.rows)
    if (w.t_rel > kConditionStart + 1.0 && w.r.keyframe) worst = std::max(worst, w.hpe());
  EXPECT_LT(worst, 2.0);
}

// The same jump with the repair switched off (threshold beyond any jump): the window absorbs
// 300 km in its clocks against the clock process model and drifts off (HPE 11 m at the first
// keyframe, 37 m at the end); the integrity monitor detects it and cannot exclude it, or the
// optimizer gives up (status failed: the solver-failure path). Before the status said so those
// epochs were ok with an HPEB of ≈ 1 m: misleading on every keyframe.
TEST(DegenerateConditions, UnrepairedClockJumpIsDegradedAndNeverMisleading) {
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.max_duration_s = 24.0;  // 4 s of it: the FDE loop runs its 6 exclusions at every keyframe
  ro.estimator.clock_jump_threshold_m = 1e12;
  ro.gnss_filter = [&](double& t, std::vector<SatelliteMeasurement>& m) {
    if (t - t0 >= kConditionStart - 1e-6)
      for (auto& s : m) s.pseudorange_m += 299792458.0 * 1e-3;
    return true;
  };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 19.5, 22.0);
  EXPECT_EQ(r.summary.gnss_epochs, 241);  // 0-24 s at 10 Hz
  expectCommon(r, r.rinex_epochs - 241, false);  // no finite PEB below the error, on every epoch
  // Every epoch from the first keyframe after the jump: not ok, no finite PEB, and either the
  // monitor's finding or (some keyframes, as the window drifts) the optimizer giving up: the
  // solver-failure path of status failed.
  const double kf = firstKeyframe(r, kConditionStart + 0.01);
  int monitor = 0, optimizer = 0, other = 0;
  for (const Row& w : r.rows) {
    if (w.t_rel < kf - 1e-6) continue;
    EXPECT_NE(w.r.status, estimator::EpochStatus::kOk) << w.t_rel;
    EXPECT_FALSE(pebFinite(w.r)) << w.t_rel;
    if (contains(w.r.reason, "integrity: fault detected and not excluded")) {
      ++monitor;
    } else if (w.r.status == estimator::EpochStatus::kFailed &&
               (contains(w.r.reason, "optimizer: ") || contains(w.r.reason, "the last keyframe failed"))) {
      ++optimizer;
    } else {
      ++other;
      ADD_FAILURE() << w.t_rel << ": " << w.r.reason;
    }
  }
  std::cout << "after the jump: " << monitor << " epochs with the monitor's fault, " << optimizer
            << " failed by the optimizer\n";
  // Which of the two depends on the solver's damping: the monitor's fault at every epoch, or at
  // a few and then "optimizer: damping too large" for the rest.
  EXPECT_GT(monitor + optimizer, 35);
  EXPECT_EQ(other, 0);
}

// EpochResult's "failed" status: an epoch the estimator cannot compute. The IMU stream stops for
// 2 s (a sensor dropout): the GNSS epochs past the last sample cannot be propagated or solved,
// and say why; when the IMU comes back the window goes on (the first keyframe integrates across
// the gap with the gap's noise, degraded) and the keyframes are ok again, with integrity available
// on most. The GNSS test over the whole smoother's window still sees the dropout's trace in the
// prior a few seconds on (its statistic at 1.01 of the threshold at 30.6 s, against 0.78 before
// the dropout): after the recovery a keyframe may be degraded by that detection, never failed.
TEST(EpochStatus, FailedWhenTheImuDoesNotCoverTheEpochAndRecovers) {
  const std::string data = dataset();
  const double t0 = startTime(data);
  RunOptions ro;
  ro.imu_filter = [&](ImuSample& s) { return !in(s.t_s - t0, 22.0, 24.0); };
  const ScenarioRun r = runScenario(ro, data);
  print(r, 21.5, 25.0);
  expectCommon(r, 0, /*recovers=*/false);
  int keyframes = 0, detected = 0, available = 0;
  for (const Row& w : r.rows) {
    if (w.t_rel < kRecovered || !w.r.keyframe) continue;
    ++keyframes;
    available += w.r.integrity.available;
    if (w.truth) {
      EXPECT_LT(w.hpe(), 5.0) << "at " << w.t_rel << " s";
    }
    if (w.r.status == estimator::EpochStatus::kOk) continue;
    EXPECT_EQ(w.r.status, estimator::EpochStatus::kDegraded) << "at " << w.t_rel << " s: " << w.r.reason;
    EXPECT_EQ(w.r.reason, "integrity: fault detected and not excluded") << "at " << w.t_rel << " s";
    ++detected;
  }
  EXPECT_GT(keyframes, 8);
  EXPECT_LE(detected, 2) << "of " << keyframes << " keyframes after the recovery";
  EXPECT_GT(available, keyframes / 2) << "integrity available on " << available << " of " << keyframes;
  const auto [failed, other] = count(r, 22.01, 24.0, [](const Row& w) {
    return w.r.status == estimator::EpochStatus::kFailed && contains(w.r.reason, "IMU does not cover") &&
           !pebFinite(w.r);
  });
  EXPECT_EQ(failed, 19);
  EXPECT_EQ(other, 0);
  EXPECT_GT(r.summary.failed, 18);
  const double kf = firstKeyframe(r, 24.0);
  expectReported(r, 24.0, kf + 0.01, "IMU gap of 2.00");
}

}  // namespace
}  // namespace imgiv::reliability
