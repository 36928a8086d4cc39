#include "imgiv/estimator/input_guard.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "imgiv/estimator/snapshot_solution.h"

namespace imgiv::estimator {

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

// Degraded for a reason the covariance states: a solve cut short, or the yaw held (its σ is in
// the covariance), or both; the protection levels stay.
bool boundStated(const EpochResult& r) {
  if (r.status != EpochStatus::kDegraded) return false;
  std::string why = r.reason;
  if (why.rfind(kYawHeldReason, 0) == 0) {
    const std::size_t more = why.find("; ");
    why = more == std::string::npos ? "" : why.substr(more + 2);
  }
  return why.empty() || why == "time budget reached";
}

// The protection levels of r withheld (the tests and exclusions stay reported).
void withholdProtectionLevels(EpochResult& r) {
  IntegrityReport& ir = r.integrity;
  if (!ir.evaluated) return;
  ir.hpeb = ir.vpeb = std::numeric_limits<double>::infinity();
  for (auto& m : ir.modes) m.hpeb = m.vpeb = std::numeric_limits<double>::infinity();
  ir.available = false;
  ir.hpeb_paper = ir.vpeb_paper = std::numeric_limits<double>::infinity();  // paper variant alike
  ir.available_paper = false;
  ir.reason = "protection level withheld: " + r.reason;
}

// Few satellites and no GNSS row in the test window: the bound was formed without the GNSS
// modes (IntegrityReport::num_satellites 0), from the IMU and vision blocks and the prior, so
// the missing satellites are outside what it assumes.
bool boundWithoutGnss(const EpochResult& r) {
  return r.status == EpochStatus::kDegraded && r.reason.starts_with("few satellites (") && r.integrity.evaluated &&
         r.integrity.num_satellites == 0;
}

}  // namespace

bool InputGuard::acceptImu(const factors::ImuSample& s, const factors::ImuSample* previous) {
  if (!std::isfinite(s.t_s) || !s.acc.allFinite() || !s.gyr.allFinite()) {
    ++notes_["IMU sample with a non-finite value dropped"];
    return false;
  }
  if (!previous) return true;
  const double dt = s.t_s - previous->t_s;
  if (dt <= 0.0) {
    ++notes_["IMU sample with " + timeOrder(dt) + " dropped"];
    return false;
  }
  if (dt > options_.max_imu_gap_s) ++notes_["IMU gap of " + fixed(dt, 3) + " s"];
  return true;
}

bool InputGuard::acceptFrame(double t, const std::vector<FeatureObservation>& features) {
  if (!std::isfinite(t)) {
    ++notes_["camera frame with a non-finite time dropped"];
    return false;
  }
  if (!std::isnan(last_frame_t_) && t <= last_frame_t_) {
    ++notes_["camera frame with " + timeOrder(t - last_frame_t_) + " dropped"];
    return false;
  }
  last_frame_t_ = t;
  const auto bad = std::count_if(features.begin(), features.end(),
                                 [](const FeatureObservation& f) { return !f.point.allFinite(); });
  if (bad > 0) notes_["feature observation with a non-finite coordinate not used"] += static_cast<int>(bad);
  return true;
}

std::optional<EpochResult> InputGuard::rejectEpochTime(double t, int satellites) {
  if (std::isfinite(t) && (std::isnan(last_gnss_t_) || t > last_gnss_t_)) {
    last_gnss_t_ = t;
    return std::nullopt;
  }
  EpochResult r;
  r.t_s = t;
  r.status = EpochStatus::kFailed;
  r.reason = !std::isfinite(t) ? "input rejected: non-finite epoch time"
             : t == last_gnss_t_ ? "input rejected: duplicate epoch time"
                                 : "input rejected: epoch time going backwards by " + fixed(last_gnss_t_ - t, 3) + " s";
  r.satellites = satellites;
  r.integrity.reason = "input rejected";
  return r;
}

std::vector<factors::SatelliteMeasurement> InputGuard::validMeasurements(
    const std::vector<factors::SatelliteMeasurement>& raw, std::vector<std::string>& notes) const {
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
  return meas;
}

void InputGuard::repairClockJump(std::vector<factors::SatelliteMeasurement>& meas, const Eigen::Vector4d& predicted,
                                 const Eigen::Vector3d& last_fix, std::vector<std::string>& notes,
                                 double prediction_sigma_m) {
  if (meas.size() < 5) return;
  const SnapshotSolution snap = solveSnapshot(meas, last_fix);
  if (!snap.valid) return;
  // The median over the constellations seen of the snapshot's clock against the predicted one.
  std::vector<double> jumps;
  std::set<int> systems;
  for (const auto& m : meas) systems.insert(m.system);
  for (int s : systems) jumps.push_back(snap.clocks_m(s) - predicted(s));
  std::nth_element(jumps.begin(), jumps.begin() + static_cast<std::ptrdiff_t>(jumps.size() / 2), jumps.end());
  const double jump = jumps[jumps.size() / 2];
  if (!(std::fabs(jump) > options_.clock_jump_threshold_m + prediction_sigma_m)) return;
  const double n_ms = std::round(jump / kMillisecondM);
  const bool whole_ms = n_ms != 0.0 && std::fabs(jump - n_ms * kMillisecondM) < options_.clock_jump_threshold_m;
  const double repair = whole_ms ? n_ms * kMillisecondM : jump;
  clock_repair_m_ += repair;
  for (auto& m : meas) m.pseudorange_m -= repair;
  notes.push_back("receiver clock jump of " + fixed(jump / kMillisecondM, 4) + " ms repaired" +
                  (whole_ms ? " (" + fixed(n_ms, 0) + " ms)" : " (not a whole millisecond: by the snapshot estimate)"));
}

void InputGuard::finishEpoch(EpochResult& r, std::vector<std::string> notes) {
  const bool bound_kept = boundStated(r) || boundWithoutGnss(r);
  for (const auto& [what, n] : notes_) notes.push_back(n > 1 ? what + " (" + std::to_string(n) + "x)" : what);
  // A fault the monitor detected and could not exclude is in the estimate: not ok, and its
  // PEB (computed as if the solution were fault free) is not a bound (an unrepaired 1 ms clock
  // jump: HPE 11-37 m under an HPEB of 1 m).
  const bool fault_remaining = r.integrity.evaluated && r.integrity.fault_remaining;
  if (fault_remaining && r.status == EpochStatus::kOk) {
    r.status = EpochStatus::kDegraded;
    r.reason = "integrity: fault detected and not excluded";
  }
  // Notes since the last keyframe concern the IMU and frames up to the next keyframe.
  if (r.keyframe || r.status == EpochStatus::kNotInitialized) notes_.clear();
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
  if (r.status != EpochStatus::kOk && (!notes.empty() || !bound_kept || fault_remaining))
    withholdProtectionLevels(r);
}

}  // namespace imgiv::estimator
