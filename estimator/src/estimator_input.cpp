// Input checks at the API boundary of Estimator (degenerate conditions): what
// addImu, addFeatures and addGnss drop or repair before the window sees it, and how the epoch's
// status, reason and integrity say so.
//  * IMU: a sample with a non-finite value, or whose time is not after the previous sample's
//    (duplicate, backwards), is dropped; an interval longer than max_imu_gap_s is a gap.
//  * Camera: a frame with a non-finite time or one not after the previous frame is dropped;
//    observations with a non-finite coordinate are not used (addVisionFactors skips them).
//    A keyframe without a frame, or whose frame has no usable feature, is reported.
//  * GNSS: an epoch whose time is non-finite or not after the previous epoch's is rejected
//    (status failed, no position: the window cannot go back in time). A pseudorange with a
//    non-finite or invalid value (σ ≤ 0, system outside G R E C) drops its satellite, a Doppler
//    with one drops only the range rate; a second measurement of the same satellite is dropped.
//    A receiver clock jump (the snapshot clock against the window's predicted clock beyond
//    clock_jump_threshold_m) is repaired by subtracting it from this and every later
//    pseudorange: by the whole number of milliseconds when the jump is within the threshold of
//    one (receivers steer their clock in 1 ms steps), else by the snapshot's estimate.
// Whatever was dropped or repaired since the last keyframe makes the next results degraded
// with the reason "input: ...", and so does a fault the integrity monitor detected and could
// not exclude ("integrity: fault detected and not excluded"). Integrity: the protection levels
// are withheld (HPEB = VPEB = ∞, unavailable; the tests and exclusions stay reported) on every
// epoch that is not ok, except "time budget reached" alone, a property of the computation
// rather than of the inputs: with few satellites, a gap, a repaired input or a remaining fault
// the fault-mode allocation behind the PEB does not cover what happened, so a finite PEB could
// fail to bound the error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "imgiv/estimator/estimator.h"
#include "imgiv/estimator/snapshot_solution.h"
#include "imgiv/factors/clock_factors.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;
using factors::Vector1;
using factors::Vector4;

namespace {

constexpr double kMillisecondM = 299792458.0 * 1e-3;  // c · 1 ms

std::string fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

std::string timeOrder(double dt) { return dt == 0.0 ? "a duplicate time" : "a time going backwards"; }

bool pseudorangeValid(const factors::SatelliteMeasurement& m) {
  const double scalars[] = {m.pseudorange_m, m.sat_clock_bias_m, m.tgd_m, m.iono_m, m.tropo_m, m.sigma_pseudorange_m,
                            m.sigma_multipath_m, m.multipath_tau_s, m.sigma_ionosphere_m, m.ionosphere_tau_s,
                            m.sigma_troposphere_zenith_m, m.troposphere_mapping, m.troposphere_tau_s};
  for (double x : scalars)
    if (!std::isfinite(x)) return false;
  return m.sat_pos_ecef_m.allFinite() && m.sigma_pseudorange_m > 0.0 && m.system >= 0 && m.system <= 3 &&
         m.sigma_multipath_m >= 0.0 && m.sigma_ionosphere_m >= 0.0 && m.sigma_troposphere_zenith_m >= 0.0 &&
         m.troposphere_mapping > 0.0 && m.multipath_tau_s > 0.0 && m.ionosphere_tau_s > 0.0 &&
         m.troposphere_tau_s > 0.0;
}

bool dopplerValid(const factors::SatelliteMeasurement& m) {
  return std::isfinite(m.range_rate_mps) && std::isfinite(m.sat_clock_drift_mps) && m.sat_vel_ecef_mps.allFinite() &&
         std::isfinite(m.sigma_range_rate_mps) && m.sigma_range_rate_mps > 0.0;
}

}  // namespace

bool Estimator::acceptImu(const factors::ImuSample& s) {
  if (!std::isfinite(s.t_s) || !s.acc.allFinite() || !s.gyr.allFinite()) {
    ++input_notes_["IMU sample with a non-finite value dropped"];
    return false;
  }
  if (imu_.empty()) return true;
  const double dt = s.t_s - imu_.back().t_s;
  if (dt <= 0.0) {
    ++input_notes_["IMU sample with " + timeOrder(dt) + " dropped"];
    return false;
  }
  if (dt > opt_.max_imu_gap_s) ++input_notes_["IMU gap of " + fixed(dt, 3) + " s"];
  return true;
}

bool Estimator::acceptFrame(double t, const std::vector<FeatureObservation>& features) {
  if (!std::isfinite(t)) {
    ++input_notes_["camera frame with a non-finite time dropped"];
    return false;
  }
  if (!std::isnan(last_frame_t_) && t <= last_frame_t_) {
    ++input_notes_["camera frame with " + timeOrder(t - last_frame_t_) + " dropped"];
    return false;
  }
  last_frame_t_ = t;
  const auto bad = std::count_if(features.begin(), features.end(),
                                 [](const FeatureObservation& f) { return !f.point.allFinite(); });
  if (bad > 0) input_notes_["feature observation with a non-finite coordinate not used"] += static_cast<int>(bad);
  return true;
}

std::vector<factors::SatelliteMeasurement> Estimator::checkGnss(double t,
                                                                const std::vector<factors::SatelliteMeasurement>& raw,
                                                                std::vector<std::string>& notes) {
  std::vector<factors::SatelliteMeasurement> meas;
  meas.reserve(raw.size());
  std::set<std::int64_t> seen;
  int bad_pr = 0, bad_doppler = 0, duplicates = 0;
  for (const factors::SatelliteMeasurement& m0 : raw) {
    if (!pseudorangeValid(m0)) { ++bad_pr; continue; }
    if (!seen.insert(m0.sat_id).second) { ++duplicates; continue; }
    factors::SatelliteMeasurement m = m0;
    if (m.has_doppler && !dopplerValid(m)) {
      m.has_doppler = false;
      ++bad_doppler;
    }
    m.pseudorange_m -= clock_repair_m_;
    meas.push_back(m);
  }
  if (bad_pr) notes.push_back(std::to_string(bad_pr) + " pseudorange(s) with a non-finite or invalid value dropped");
  if (bad_doppler) notes.push_back(std::to_string(bad_doppler) + " Doppler(s) with a non-finite or invalid value not used");
  if (duplicates) notes.push_back(std::to_string(duplicates) + " repeated satellite(s) in the epoch dropped");

  // Receiver clock jump: the snapshot's clocks against the clocks the window predicts at t.
  if (!window_started_ || window_.empty() || meas.size() < 5) return meas;
  const SnapshotSolution snap = solveSnapshot(meas, initializer_.lastFix().value_or(Eigen::Vector3d::Zero()));
  if (!snap.valid) return meas;
  const std::uint64_t i = window_.back().index;
  const Vector4 predicted =
      values().at<Vector4>(C(i)) + Vector4::Constant(values().at<Vector1>(D(i))(0) * (t - window_.back().t));
  std::vector<double> jumps;
  std::set<int> systems;
  for (const auto& m : meas) systems.insert(m.system);
  for (int s : systems) jumps.push_back(snap.clocks_m(s) - predicted(s));
  std::nth_element(jumps.begin(), jumps.begin() + static_cast<std::ptrdiff_t>(jumps.size() / 2), jumps.end());
  const double jump = jumps[jumps.size() / 2];
  if (!(std::fabs(jump) > opt_.clock_jump_threshold_m)) return meas;
  const double n_ms = std::round(jump / kMillisecondM);
  const bool whole_ms = n_ms != 0.0 && std::fabs(jump - n_ms * kMillisecondM) < opt_.clock_jump_threshold_m;
  const double repair = whole_ms ? n_ms * kMillisecondM : jump;
  clock_repair_m_ += repair;
  for (auto& m : meas) m.pseudorange_m -= repair;
  notes.push_back("receiver clock jump of " + fixed(jump / kMillisecondM, 4) + " ms repaired" +
                  (whole_ms ? " (" + fixed(n_ms, 0) + " ms)" : " (not a whole millisecond: by the snapshot estimate)"));
  return meas;
}

std::optional<EpochResult> Estimator::addGnss(double t, const std::vector<factors::SatelliteMeasurement>& raw) {
  if (!std::isfinite(t) || (!std::isnan(last_gnss_t_) && t <= last_gnss_t_)) {
    EpochResult r;
    r.t_s = t;
    r.status = EpochStatus::kFailed;
    r.reason = !std::isfinite(t) ? "input rejected: non-finite epoch time"
               : t == last_gnss_t_ ? "input rejected: duplicate epoch time"
                                   : "input rejected: epoch time going backwards by " + fixed(last_gnss_t_ - t, 3) + " s";
    r.satellites = static_cast<int>(raw.size());
    r.integrity.reason = "input rejected";
    return r;
  }
  last_gnss_t_ = t;
  std::vector<std::string> notes;
  const std::vector<factors::SatelliteMeasurement> meas = checkGnss(t, raw, notes);
  std::optional<EpochResult> res = processGnss(t, meas);
  if (res) finishEpoch(*res, std::move(notes));
  return res;
}

void Estimator::finishEpoch(EpochResult& r, std::vector<std::string> notes) {
  const bool only_time_budget = r.status == EpochStatus::kDegraded && r.reason == "time budget reached";
  if (r.keyframe && opt_.camera.enabled) {
    const std::vector<FeatureObservation>* frame = vision_.frameAt(r.t_s);
    if (!frame) notes.push_back("camera: no frame at the keyframe");
    else if (std::none_of(frame->begin(), frame->end(), [](const FeatureObservation& f) { return f.point.allFinite(); }))
      notes.push_back("camera: no feature in the keyframe's frame");
  }
  for (const auto& [what, n] : input_notes_) notes.push_back(n > 1 ? what + " (" + std::to_string(n) + "x)" : what);
  // A fault the monitor detected and could not exclude is in the estimate: not ok, and its
  // PEB (computed as if the solution were fault free) is not a bound (an unrepaired 1 ms clock
  // jump: HPE 11-37 m under an HPEB of 1 m).
  const bool fault_remaining = r.integrity.evaluated && r.integrity.fault_remaining;
  if (fault_remaining && r.status == EpochStatus::kOk) {
    r.status = EpochStatus::kDegraded;
    r.reason = "integrity: fault detected and not excluded";
  }
  // Notes since the last keyframe concern the IMU and frames up to the next keyframe.
  if (r.keyframe || r.status == EpochStatus::kNotInitialized) input_notes_.clear();
  if (!notes.empty()) {
    std::string text = "input: ";
    for (std::size_t j = 0; j < notes.size(); ++j) text += (j ? "; " : "") + notes[j];
    if (r.status == EpochStatus::kOk) {
      r.status = EpochStatus::kDegraded;
      r.reason = text;
    } else {
      r.reason += "; " + text;
    }
  }
  if (r.status != EpochStatus::kOk && (!notes.empty() || !only_time_budget || fault_remaining)) {
    IntegrityReport& ir = r.integrity;
    if (ir.evaluated) {
      ir.hpeb = ir.vpeb = std::numeric_limits<double>::infinity();
      for (auto& m : ir.modes) m.hpeb = m.vpeb = std::numeric_limits<double>::infinity();
      ir.available = false;
      ir.hpeb_paper = ir.vpeb_paper = std::numeric_limits<double>::infinity();  // paper variant alike
      ir.available_paper = false;
      ir.reason = "protection level withheld: " + r.reason;
    }
  }
  if (r.keyframe) {
    last_kf_result_.status = r.status;
    last_kf_result_.reason = r.reason;
  }
}

}  // namespace imgiv::estimator
