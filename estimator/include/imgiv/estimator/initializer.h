#pragma once
// The start of the window without truth (estimator.h, "Initialization"):
//  1. standstill: while the IMU is still (|a − ā| < 0.3 m/s², |ω − ω̄| < 0.05 rad/s per sample)
//     the means give the gravity direction (roll, pitch), the gyro bias and |g|;
//  2. after the first motion, strapdown propagation of attitude and velocity (the standstill's
//     gyro bias, accelerometer bias 0) in a w frame of arbitrary yaw;
//  3. at a GNSS epoch where the Doppler velocity of the snapshot solution and the IMU velocity
//     both exceed yaw_init_speed_mps horizontally, their heading difference rotates the IMU
//     state into a w frame parallel to ENU at the snapshot position (GVINS's yaw alignment).
// Before step 3, with hold_yaw, a GNSS epoch with a snapshot fix and a levelled attitude (a
// standstill of min_standstill_s, or the strapdown after it) gives a yaw-held start: the
// attitude in a w frame whose yaw is the levelling's arbitrary one (estimator.h, "Held yaw").
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/rot3.h"
#include "imgiv/estimator/epoch_result.h"
#include "imgiv/estimator/snapshot_solution.h"
#include "imgiv/factors/imu_preintegration.h"
#include "imgiv/factors/satellite_measurement.h"

namespace imgiv::estimator {

struct InitializerOptions {
  /// A standstill shorter than this gives no attitude (the window never starts).
  double min_standstill_s = 1.0;
  /// Horizontal speed of both the GNSS and the IMU velocity needed to align the yaw.
  double yaw_init_speed_mps = 0.8;
  /// |g| [m/s²]; ≤ 0: |ā| of the standstill.
  double gravity_magnitude = 0.0;
  /// A yaw-held start (Alignment::yaw_held) before the yaw can be aligned.
  bool hold_yaw = false;
  /// Output origin of the not-initialized results' ENU position; the snapshot fix when not set.
  std::optional<Eigen::Vector3d> enu_origin_ecef;
};

/// The first keyframe's state, in the w frame parallel to ENU at snapshot.position_ecef.
struct Alignment {
  SnapshotSolution snapshot;
  Rot3 R_wb;
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  /// (0, 0, −|g|).
  Eigen::Vector3d gravity_w = Eigen::Vector3d::Zero();
  /// The yaw is not aligned: w has the levelling's arbitrary yaw, not ENU's.
  bool yaw_held = false;
};

class Initializer {
 public:
  explicit Initializer(InitializerOptions options = {});

  /// Every accepted IMU sample in time order; previous: the sample before it (null for the first).
  void addImu(const factors::ImuSample* previous, const factors::ImuSample& sample);
  /// At a GNSS epoch (the IMU covering it): the alignment when the yaw can be aligned; else,
  /// with hold_yaw and a levelled attitude, a yaw-held alignment; else nullopt. `result` is the
  /// epoch's answer without a window: status not initialized, the snapshot fix when there is
  /// one, and the reason the yaw is not aligned.
  std::optional<Alignment> tryAlign(double t, const std::vector<factors::SatelliteMeasurement>& meas,
                                    EpochResult& result);

  bool moving() const { return moving_; }
  /// The last snapshot fix (a warm start for later snapshot solutions), if any.
  const std::optional<Eigen::Vector3d>& lastFix() const { return last_fix_; }

 private:
  void updateStandstill(const factors::ImuSample* previous, const factors::ImuSample& s);
  void propagate(const factors::ImuSample& s0, const factors::ImuSample& s1);
  /// The yaw-held start at the snapshot: the standstill's levelling, or the strapdown state.
  std::optional<Alignment> heldAlignment(const SnapshotSolution& snap) const;

  InitializerOptions opt_;
  double first_t_;
  double last_t_;
  bool moving_ = false;
  int still_count_ = 0;
  Eigen::Vector3d acc_sum_ = Eigen::Vector3d::Zero(), gyr_sum_ = Eigen::Vector3d::Zero();
  bool attitude_ready_ = false;
  Rot3 R_wb_;
  Eigen::Vector3d v_w_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity_w_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> last_fix_;
};

/// An EpochResult with status not initialized and this reason.
EpochResult notInitializedResult(double t, const std::string& reason);

}  // namespace imgiv::estimator
