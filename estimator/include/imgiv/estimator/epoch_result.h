#pragma once
// What the estimator hands back for each output epoch (a GNSS epoch that became a keyframe).
#include <string>

#include <Eigen/Core>

#include "imgiv/estimator/integrity_options.h"

namespace imgiv::estimator {

enum class EpochStatus { kOk, kDegraded, kNotInitialized, kFailed };
const char* toString(EpochStatus status);
/// The reason of a degraded epoch of the yaw-held window (estimator.h, "Held yaw"), which keeps
/// its protection levels.
inline constexpr const char* kYawHeldReason = "yaw unobservable: yaw held at the levelling's guess";

/// Number of factors of each sensor block in the window at the epoch.
struct FactorCounts {
  int imu = 0;
  int pseudorange = 0;
  int doppler = 0;
  int vision = 0;
  int clock = 0;       // clock bias and drift process factors
  int prior = 0;       // PriorFactor<T> (initialization)
  int marginal = 0;    // LinearPriorFactor left by marginalization
  int excluded = 0;    // ExcludedFactor: removed by fault exclusion
  int gnss_error = 0;  // Gauss-Markov and stationary priors of the correlated GNSS error states
  int total() const { return imu + pseudorange + doppler + vision + clock + prior + marginal + excluded + gnss_error; }
};

struct EpochResult {
  double t_s = 0.0;  // GPS seconds
  EpochStatus status = EpochStatus::kNotInitialized;
  std::string reason;  // "ok" or why not
  bool has_position = false;
  /// Position of the IMU (antenna at zero lever arm) in ECEF, and in ENU at the output origin
  /// (EstimatorOptions::enu_origin_ecef, or the anchor when not set).
  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_enu = Eigen::Vector3d::Zero();
  /// Marginal covariance of position_enu [m²] (from core's Marginals, ψ included).
  Eigen::Matrix3d covariance_enu = Eigen::Matrix3d::Zero();
  Eigen::Vector3d velocity_enu = Eigen::Vector3d::Zero();
  /// Attitude of the IMU body in the output ENU frame, R_enu_b (ψ included), when the window
  /// holds it (has_attitude; not before the yaw is aligned).
  bool has_attitude = false;
  Eigen::Matrix3d R_enu_body = Eigen::Matrix3d::Identity();
  double solve_time_s = 0.0;     // optimization + marginalization + marginals of this epoch
  int iterations = 0;
  int satellites = 0;            // pseudoranges used at this epoch
  FactorCounts factors;
  /// True for a keyframe (solved); false for a GNSS epoch between keyframes, whose state is
  /// the IMU prediction from the last keyframe.
  bool keyframe = false;
  IntegrityReport integrity;
};

}  // namespace imgiv::estimator
