#pragma once
// InputGuard: the checks at the estimator's API boundary (degenerate conditions), and how an
// epoch's status, reason and integrity say what they found. Estimator runs every input
// through one; nothing here throws on bad data.
//  * IMU: a sample with a non-finite value, or whose time is not after the previous sample's
//    (duplicate, backwards), is dropped; an interval longer than max_imu_gap_s is a gap.
//  * Camera: a frame with a non-finite time or one not after the previous frame is dropped;
//    observations with a non-finite coordinate are counted (the vision builder skips them).
//  * GNSS: an epoch whose time is non-finite or not after the previous epoch's is rejected
//    (status failed, no position: the window cannot go back in time). A pseudorange with a
//    non-finite or invalid value (σ ≤ 0, system outside G R E C) drops its satellite, a Doppler
//    with one drops only the range rate; a second measurement of the same satellite is dropped.
//    A receiver clock jump (the snapshot clock against the window's predicted clock beyond
//    clock_jump_threshold_m plus the prediction's σ) is repaired by subtracting it from this and every later
//    pseudorange: by the whole number of milliseconds when the jump is within the threshold of
//    one (receivers steer their clock in 1 ms steps), else by the snapshot's estimate.
// Whatever was dropped or repaired since the last keyframe makes the next results degraded
// with the reason "input: ...", and so does a fault the integrity monitor detected and could
// not exclude ("integrity: fault detected and not excluded"). Integrity: the protection levels
// are withheld (HPEB = VPEB = ∞, unavailable; the tests and exclusions stay reported) on every
// epoch that is not ok, except "time budget reached" alone, a property of the computation
// rather than of the inputs, and "few satellites" alone when the test window holds no GNSS row
// (a GNSS outage: the PEB is then formed from the IMU and vision modes alone, without GNSS
// modes, IntegrityReport::num_satellites 0): with few satellites in the test window, a gap, a
// repaired input or a remaining fault the fault-mode allocation behind the PEB does not cover
// what happened, so a finite PEB could fail to bound the error.
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/estimator/epoch_result.h"
#include "imgiv/estimator/vision_landmarks.h"
#include "imgiv/factors/imu_preintegration.h"
#include "imgiv/factors/satellite_measurement.h"

namespace imgiv::estimator {

struct InputGuardOptions {
  /// An IMU interval longer than this is a gap [s] (the Estimator passes ImuParams::max_sample_interval_s).
  double max_imu_gap_s = 0.05;
  /// A common offset of the pseudoranges against the predicted receiver clock beyond this is a
  /// clock jump [m].
  double clock_jump_threshold_m = 1000.0;
};

class InputGuard {
 public:
  explicit InputGuard(InputGuardOptions options = {}) : options_(options) {}

  /// Whether to use the sample; previous: the last accepted one (nullptr for the first).
  bool acceptImu(const factors::ImuSample& sample, const factors::ImuSample* previous);
  /// Whether to use the frame (its time is then the last frame's).
  bool acceptFrame(double t, const std::vector<FeatureObservation>& features);
  /// The failed result of an epoch whose time is not finite or not after the last accepted
  /// epoch's; nullopt (and t becomes the last epoch's time) when it is accepted.
  std::optional<EpochResult> rejectEpochTime(double t, int satellites);
  /// The epoch's valid measurements, each with the clock repairs so far applied; what was
  /// dropped is appended to notes.
  std::vector<factors::SatelliteMeasurement> validMeasurements(const std::vector<factors::SatelliteMeasurement>& raw,
                                                               std::vector<std::string>& notes) const;
  /// Repairs a receiver clock jump in meas (see the file comment): predicted_clocks are the
  /// window's receiver clocks (G R E C) predicted at the epoch, prediction_sigma_m their
  /// uncertainty (a drift not measured yet), last_fix the snapshot's starting point. Needs at
  /// least five measurements; a repair is appended to notes.
  void repairClockJump(std::vector<factors::SatelliteMeasurement>& meas, const Eigen::Vector4d& predicted_clocks,
                       const Eigen::Vector3d& last_fix, std::vector<std::string>& notes,
                       double prediction_sigma_m = 0.0);
  /// Adds the notes of this epoch and those kept since the last keyframe to r's status and
  /// reason, degrades an ok epoch whose integrity found a fault it could not exclude, and
  /// withholds the protection levels as the file comment says. The kept notes are cleared at a
  /// keyframe (or an epoch before initialization).
  void finishEpoch(EpochResult& r, std::vector<std::string> notes);

 private:
  InputGuardOptions options_;
  // What was dropped or repaired since the last keyframe (what → count).
  std::map<std::string, int> notes_;
  double last_gnss_t_ = std::numeric_limits<double>::quiet_NaN();
  double last_frame_t_ = std::numeric_limits<double>::quiet_NaN();
  double clock_repair_m_ = 0.0;  // the clock jumps repaired so far
};

}  // namespace imgiv::estimator
