// InputGuard: what it drops, what it repairs (against the closed form of a whole-millisecond
// clock step) and what the results then say.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "imgiv/core/geodesy.h"
#include "imgiv/estimator/input_guard.h"
#include "imgiv/estimator/snapshot_solution.h"

namespace imgiv::estimator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMillisecondM = geodesy::kSpeedOfLight * 1e-3;

// Eight GPS satellites at 20 200 km altitude spread over the sky of a receiver in Hong Kong,
// ranges with a receiver clock of clock_m.
std::vector<factors::SatelliteMeasurement> epoch(double clock_m) {
  const geodesy::Geodetic site{22.3 * M_PI / 180.0, 114.2 * M_PI / 180.0, 30.0};
  const Eigen::Vector3d receiver = geodesy::geodeticToEcef(site);
  const Eigen::Matrix3d R = geodesy::rotationEnuToEcef(site);
  std::vector<factors::SatelliteMeasurement> meas;
  for (int s = 0; s < 8; ++s) {
    const double az = s * 0.785, el = 0.3 + 0.15 * (s % 4);
    const Eigen::Vector3d los_enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    factors::SatelliteMeasurement m;
    m.sat_id = s + 1;
    m.system = 0;
    m.sat_pos_ecef_m = receiver + 2.2e7 * (R * los_enu);
    m.pseudorange_m = (m.sat_pos_ecef_m - receiver).norm() + clock_m;
    meas.push_back(m);
  }
  return meas;
}

TEST(InputGuard, DropsImuSamplesOutOfOrderOrNotFiniteAndReportsGaps) {
  InputGuard guard({0.05, 1000.0});
  factors::ImuSample a, b, c;
  a.t_s = 1.0;
  b.t_s = 1.0;  // duplicate
  c.t_s = 1.2;  // a 0.2 s gap
  EXPECT_TRUE(guard.acceptImu(a, nullptr));
  EXPECT_FALSE(guard.acceptImu(b, &a));
  EXPECT_TRUE(guard.acceptImu(c, &a));
  factors::ImuSample bad = c;
  bad.t_s = 1.3;
  bad.acc.x() = kNaN;
  EXPECT_FALSE(guard.acceptImu(bad, &c));
  EpochResult r;
  r.keyframe = true;
  r.status = EpochStatus::kOk;
  r.reason = "ok";
  guard.finishEpoch(r, {});
  EXPECT_EQ(r.status, EpochStatus::kDegraded);
  EXPECT_NE(r.reason.find("IMU sample with a duplicate time dropped"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("IMU gap of 0.200 s"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("IMU sample with a non-finite value dropped"), std::string::npos) << r.reason;
  // Cleared at the keyframe: the next one is ok.
  EpochResult next;
  next.keyframe = true;
  next.status = EpochStatus::kOk;
  next.reason = "ok";
  guard.finishEpoch(next, {});
  EXPECT_EQ(next.status, EpochStatus::kOk);
}

TEST(InputGuard, RejectsEpochTimesThatDoNotAdvance) {
  InputGuard guard;
  EXPECT_FALSE(guard.rejectEpochTime(10.0, 8));
  const auto duplicate = guard.rejectEpochTime(10.0, 8);
  ASSERT_TRUE(duplicate);
  EXPECT_EQ(duplicate->status, EpochStatus::kFailed);
  EXPECT_EQ(duplicate->reason, "input rejected: duplicate epoch time");
  const auto backwards = guard.rejectEpochTime(9.5, 8);
  ASSERT_TRUE(backwards);
  EXPECT_EQ(backwards->reason, "input rejected: epoch time going backwards by 0.500 s");
  EXPECT_TRUE(guard.rejectEpochTime(kNaN, 8));
  EXPECT_FALSE(guard.rejectEpochTime(10.1, 8));
}

TEST(InputGuard, DropsInvalidAndRepeatedSatellitesAndInvalidDopplersOnly) {
  InputGuard guard;
  std::vector<factors::SatelliteMeasurement> raw = epoch(100.0);
  raw[1].sigma_pseudorange_m = 0.0;           // invalid σ: the satellite goes
  raw[2].pseudorange_m = kNaN;                // non-finite: the satellite goes
  raw.push_back(raw[0]);                      // repeated: the copy goes
  raw[3].has_doppler = true;
  raw[3].range_rate_mps = kNaN;               // only the Doppler goes
  std::vector<std::string> notes;
  const auto meas = guard.validMeasurements(raw, notes);
  ASSERT_EQ(meas.size(), 6u);
  EXPECT_EQ(meas[1].sat_id, 4);
  EXPECT_FALSE(meas[1].has_doppler);
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0], "2 pseudorange(s) with a non-finite or invalid value dropped");
  EXPECT_EQ(notes[1], "1 Doppler(s) with a non-finite or invalid value not used");
  EXPECT_EQ(notes[2], "1 repeated satellite(s) in the epoch dropped");
}

TEST(InputGuard, RepairsAWholeMillisecondClockJumpHereAndInLaterEpochs) {
  InputGuard guard({0.05, 1000.0});
  const double clock_m = 5000.0;
  const std::vector<factors::SatelliteMeasurement> clean = epoch(clock_m);
  const SnapshotSolution reference = solveSnapshot(clean);
  ASSERT_TRUE(reference.valid);
  // The receiver steps its clock by 3 ms (plus 20 m of drift the window did not predict).
  std::vector<factors::SatelliteMeasurement> jumped = epoch(clock_m + 3.0 * kMillisecondM + 20.0);
  std::vector<std::string> notes;
  guard.repairClockJump(jumped, reference.clocks_m, reference.position_ecef, notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("(3 ms)"), std::string::npos) << notes[0];
  for (std::size_t s = 0; s < jumped.size(); ++s)
    EXPECT_NEAR(jumped[s].pseudorange_m, clean[s].pseudorange_m + 20.0, 1e-6);
  // Later epochs get the same repair through validMeasurements.
  std::vector<std::string> later_notes;
  const auto later = guard.validMeasurements(epoch(clock_m + 3.0 * kMillisecondM), later_notes);
  EXPECT_TRUE(later_notes.empty());
  for (std::size_t s = 0; s < later.size(); ++s) EXPECT_NEAR(later[s].pseudorange_m, clean[s].pseudorange_m, 1e-6);
}

TEST(InputGuard, RepairsAJumpOfNoWholeMillisecondByTheSnapshotAndIgnoresSmallOffsets) {
  InputGuard guard({0.05, 1000.0});
  const std::vector<factors::SatelliteMeasurement> clean = epoch(0.0);
  const SnapshotSolution reference = solveSnapshot(clean);
  ASSERT_TRUE(reference.valid);
  std::vector<factors::SatelliteMeasurement> small = epoch(900.0);  // below the threshold
  std::vector<std::string> notes;
  guard.repairClockJump(small, reference.clocks_m, reference.position_ecef, notes);
  EXPECT_TRUE(notes.empty());
  EXPECT_NEAR(small[0].pseudorange_m, clean[0].pseudorange_m + 900.0, 1e-9);
  std::vector<factors::SatelliteMeasurement> half = epoch(0.5 * kMillisecondM);
  guard.repairClockJump(half, reference.clocks_m, reference.position_ecef, notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("not a whole millisecond"), std::string::npos) << notes[0];
  for (std::size_t s = 0; s < half.size(); ++s) EXPECT_NEAR(half[s].pseudorange_m, clean[s].pseudorange_m, 1e-3);
}

// A receiver without Dopplers drifting 1.4 ppm: 30 s after the first keyframe its clock is
// 12.5 km off the prediction with the drift still 0. With the prediction's σ (the drift prior's
// 1000 m/s times 30 s) that is no jump; without it, it is "repaired"; a 1 ms step is a jump either way.
TEST(InputGuard, AnOffsetWithinThePredictionsSigmaIsNoJump) {
  InputGuard guard({0.05, 1000.0});
  const SnapshotSolution reference = solveSnapshot(epoch(0.0));
  ASSERT_TRUE(reference.valid);
  const double drift_offset_m = 417.0 * 30.0;
  std::vector<factors::SatelliteMeasurement> drifted = epoch(drift_offset_m);
  std::vector<std::string> notes;
  guard.repairClockJump(drifted, reference.clocks_m, reference.position_ecef, notes, 1000.0 * 30.0);
  EXPECT_TRUE(notes.empty());
  EXPECT_NEAR(drifted[0].pseudorange_m, epoch(drift_offset_m)[0].pseudorange_m, 1e-9);
  std::vector<factors::SatelliteMeasurement> stepped = epoch(drift_offset_m + kMillisecondM);
  guard.repairClockJump(stepped, reference.clocks_m, reference.position_ecef, notes, 1000.0 * 30.0);
  ASSERT_EQ(notes.size(), 1u);
  InputGuard unaware({0.05, 1000.0});
  std::vector<std::string> unaware_notes;
  std::vector<factors::SatelliteMeasurement> again = epoch(drift_offset_m);
  unaware.repairClockJump(again, reference.clocks_m, reference.position_ecef, unaware_notes);
  ASSERT_EQ(unaware_notes.size(), 1u);
  EXPECT_NE(unaware_notes[0].find("0.0417 ms"), std::string::npos) << unaware_notes[0];
}

// A keyframe whose integrity step was evaluated and gave an available bound.
EpochResult boundedKeyframe(EpochStatus status, const std::string& reason, double hpeb) {
  EpochResult r;
  r.keyframe = true;
  r.status = status;
  r.reason = reason;
  r.integrity.evaluated = true;
  r.integrity.hpeb = hpeb;
  r.integrity.available = true;
  return r;
}

TEST(InputGuard, WithholdsTheProtectionLevelsOfAnEpochThatIsNotOk) {
  InputGuard guard;
  EpochResult r = boundedKeyframe(EpochStatus::kOk, "ok", 3.0);
  r.integrity.fault_remaining = true;
  guard.finishEpoch(r, {});
  EXPECT_EQ(r.status, EpochStatus::kDegraded);
  EXPECT_EQ(r.reason, "integrity: fault detected and not excluded");
  EXPECT_TRUE(std::isinf(r.integrity.hpeb));
  EXPECT_FALSE(r.integrity.available);
  // "time budget reached" alone keeps them.
  EpochResult slow = boundedKeyframe(EpochStatus::kDegraded, "time budget reached", 3.0);
  guard.finishEpoch(slow, {});
  EXPECT_EQ(slow.integrity.hpeb, 3.0);
  EXPECT_TRUE(slow.integrity.available);
}

// Few satellites: withheld while the test window has GNSS rows (N_sat > 0: the allocation's GNSS
// modes assume satellites that are missing); kept when it has none (N_sat 0, a GNSS outage: the
// bound of the IMU and vision modes alone), unless a note or a remaining fault comes with it.
TEST(InputGuard, KeepsTheBoundFormedWithoutGnssInAnOutage) {
  auto fewSatellites = [](int test_window_satellites) {
    EpochResult r = boundedKeyframe(EpochStatus::kDegraded, "few satellites (0)", 4.0);
    r.integrity.num_satellites = test_window_satellites;
    return r;
  };
  InputGuard guard;
  EpochResult outage = fewSatellites(0);
  guard.finishEpoch(outage, {});
  EXPECT_EQ(outage.integrity.hpeb, 4.0);
  EXPECT_TRUE(outage.integrity.available);
  EpochResult rows_before_outage = fewSatellites(12);
  guard.finishEpoch(rows_before_outage, {});
  EXPECT_TRUE(std::isinf(rows_before_outage.integrity.hpeb));
  EXPECT_FALSE(rows_before_outage.integrity.available);
  EpochResult with_note = fewSatellites(0);
  guard.finishEpoch(with_note, {"1 pseudorange(s) with a non-finite or invalid value dropped"});
  EXPECT_TRUE(std::isinf(with_note.integrity.hpeb));
  EpochResult with_fault = fewSatellites(0);
  with_fault.integrity.fault_remaining = true;
  guard.finishEpoch(with_fault, {});
  EXPECT_TRUE(std::isinf(with_fault.integrity.hpeb));
  EXPECT_FALSE(with_fault.integrity.available);
}

}  // namespace
}  // namespace imgiv::estimator
