#pragma once
// The GNSS/INS/Vision sliding-window smoother, an embeddable object fed in time order:
//   addImu(sample)            every IMU sample (time-ordered, before the GNSS epochs they cover)
//   addGnss(t, measurements)  a GNSS epoch of already-corrected SatelliteMeasurements
//   addFeatures(t, features)  a camera frame of (feature id, normalized-plane point)
// No file I/O. Keys as factors/README.md: P Q V B C D per keyframe index, Y(0) the yaw offset.
//
// Initialization without truth (initializer.h): levelling at a standstill, strapdown while
// moving, and the yaw aligned with the GNSS Doppler velocity; the window then starts at the
// snapshot fix, in a w frame parallel to ENU there, with the snapshot's clocks.
//  The yaw offset ψ = Y(0) is then a pure gauge (rotating w about the vertical and ψ together
//  leaves every factor unchanged), held at 0 by a tight prior; the heading is the body's.
//
// Held yaw (hold_yaw_before_alignment, off by default; imgiv run --hold-yaw): before the alignment, at the first
// epoch with a snapshot fix after min_standstill_s of standstill, the window starts in the w
// frame of the levelling (roll and pitch from gravity, the yaw arbitrary). The roles of the two
// yaw priors swap: the body's heading in w is the gauge (1e-3 rad) and ψ, the yaw of w against
// ENU, gets prior_held_yaw_rad (the σ of a yaw uniform over the circle): its covariance, through
// the lever arms, the position map's ∂/∂ψ and the vision factors, is in every covariance and
// protection level. Such epochs are degraded, reason "yaw unobservable: yaw held …", with their
// bound. The initializer keeps running; when it aligns the yaw the window is started again,
// aligned, at that epoch: from there the run is the one without the held start.
//
// Window: keyframes are GNSS epochs, chosen by time and parallax as VINS-Mono does: one at
// least every keyframe_interval_s (default 0.5 s), earlier (≥ min_keyframe_interval_s) when
// the features moved by keyframe_parallax_px on average since the last keyframe or tracking is
// being lost. The GNSS epochs in between get no states; by default no factors either (their
// multipath, the dominant error, is correlated over 15 s: the states of the keyframes carry it);
// with gnss_between_keyframes their factors are attached to the last keyframe's states through
// the IMU. They are output as IMU predictions from the last keyframe.
// Each keyframe has its own GNSS factors (pseudorange + Doppler, no interpolation), an
// ImuFactor and clock factors to the previous keyframe. The window is core's FixedLagSmoother
// (fixed_lag_smoother.h) with a lag of window_size keyframes: a keyframe's states carry its
// time, so past window_size keyframes the oldest is marginalized (Schur complement into a
// LinearPriorFactor with the first-estimate linearization held). The yaw offset, the GNSS
// error states (gnss_error_states.h) and the landmarks have no timestamp: the yaw stays, the
// error states leave when their chains say (WindowUpdate::marginalize), the landmarks with
// their last factor. The sensor builders write each keyframe into a WindowUpdate
// (window_update.h), handed to the smoother unsolved; the solve is a second update that first
// drops the landmarks that cannot be evaluated (optimizeWindow). A bounded number of LM
// iterations per epoch, the newest keyframe's states eliminated last (optimizerParams).
//
// Vision (CameraOptions::enabled; vision_landmarks.h): the camera frame nearest to a keyframe's
// time (within max_frame_offset_s, its features moved to the keyframe's time by their image
// velocities: camera_frame_buffer.h) gives the keyframe's feature observations, as inverse-depth landmarks anchored in the first
// keyframe that sees them; marginalizing the oldest keyframe drops the landmarks anchored in it.
#include <chrono>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/fixed_lag_smoother.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/pose3.h"
#include "imgiv/core/rot3.h"
#include "imgiv/core/values.h"
#include "imgiv/estimator/epoch_result.h"
#include "imgiv/estimator/gnss_factor_builder.h"
#include "imgiv/estimator/imu_factor_builder.h"
#include "imgiv/estimator/initializer.h"
#include "imgiv/estimator/input_guard.h"
#include "imgiv/estimator/integrity_options.h"
#include "imgiv/estimator/snapshot_solution.h"
#include "imgiv/estimator/vision_landmarks.h"
#include "imgiv/estimator/window_graph.h"
#include "imgiv/estimator/window_update.h"
#include "imgiv/factors/gnss_receiver_model.h"
#include "imgiv/factors/imu_preintegration.h"
#include "imgiv/factors/running_preintegration.h"
#include "imgiv/factors/satellite_measurement.h"

namespace imgiv::estimator {

struct EstimatorOptions {
  /// IMU noise densities and gravity (gravity_w = (0, 0, −g)); gravity_magnitude ≤ 0 takes
  /// |ā| of the standstill instead of imu.gravity_w.
  factors::ImuParams imu;
  double gravity_magnitude = 0.0;
  int window_size = 10;
  /// Keyframe selection (VINS-Mono's rule with a GNSS clock): a GNSS epoch becomes a keyframe
  /// when keyframe_interval_s has passed since the last one, or earlier (but not before
  /// min_keyframe_interval_s) when the camera has moved: the mean displacement of the features
  /// shared with the last keyframe's frame reaches keyframe_parallax_px, or fewer than
  /// keyframe_min_tracked of them are left (tracking is being lost). parallax ≤ 0: time only.
  double keyframe_interval_s = 0.5;
  double min_keyframe_interval_s = 0.2;
  double keyframe_parallax_px = 30.0;
  int keyframe_min_tracked = 20;
  /// The GNSS epochs between keyframes reach the window: their pseudoranges and Dopplers on the
  /// earlier keyframe's states through the IMU pre-integration to their time
  /// (factors/imu_propagated_gnss_factors.h), added when they arrive and solved at the next
  /// keyframe. false: they get no factors (their results are IMU predictions either way).
  bool gnss_between_keyframes = false;
  /// Of those epochs, one is attached when at least this long after the keyframe or the last
  /// one attached (0: every epoch). The rows cost solve and integrity time; at 10 Hz their
  /// multipath is nearly the keyframe's (τ = 15 s), so every fifth epoch keeps most of the
  /// information (the white noise of a 2 Hz stream, as keyframes 0.5 s apart have).
  double gnss_between_interval_s = 0.0;
  /// LM iterations per epoch at most; an ordinary epoch stops after 2-4 on the cost tolerance,
  /// the first epochs after a GNSS outage need ~10-20 (6 left a 100 m error after a 60 s outage).
  int max_iterations = 20;
  /// Before each keyframe's solve, the window's IMU factors whose B_i estimate has moved past
  /// imu's re-integration thresholds from the bias they were integrated about are integrated
  /// again about the estimate (ImuFactorBuilder::reintegrateMoved); the others keep the
  /// first-order bias correction (Forster eq. 44). Factors already in the marginalization prior
  /// keep theirs. estimator/README.md, "IMU re-integration", has the figures.
  bool reintegrate_imu = true;
  double relative_cost_tolerance = 1e-4;
  double time_budget_s = 0.1;
  double min_standstill_s = 1.0;
  double yaw_init_speed_mps = 0.8;
  /// Before the yaw is aligned, a yaw-held window (file comment) instead of no answer.
  bool hold_yaw_before_alignment = false;
  /// σ of ψ in the yaw-held window [rad]: π/√3, the σ of a yaw uniform on (−π, π].
  double prior_held_yaw_rad = 1.8138;
  int min_satellites = 6;  // below: degraded
  /// Receiver clock process noise (two-state model) in m²/s and m²/s³.
  double clock_q_bias_m2_per_s = 1.0;
  double clock_q_drift_m2_per_s3 = 0.1;
  /// Initial priors of the first keyframe (σ).
  double prior_position_m = 5.0;
  double prior_velocity_mps = 0.3;
  double prior_roll_pitch_rad = 0.03;
  double prior_heading_rad = 0.3;
  double prior_accel_bias_mps2 = 0.1;
  double prior_gyro_bias_radps = 0.003;
  /// The first keyframe's receiver clock drift: the snapshot's from the Dopplers, with this σ
  /// [m/s]; without Dopplers (RINEX 2 code-and-carrier files) the snapshot has none, and the
  /// drift starts at 0 with prior_drift_without_doppler_mps: a TCXO's frequency offset of a few
  /// ppm (1 ppm = 300 m/s). Until a second keyframe's pseudoranges measure it, the clock
  /// predicted for the next epoch is then uncertain by that σ times the interval, and the clock
  /// jump test allows it (InputGuard::repairClockJump's prediction_sigma_m): a receiver
  /// drifting 1.4 ppm is 12.5 km off its drift-free prediction after 30 s, which is no jump.
  double prior_drift_mps = 1.0;
  double prior_drift_without_doppler_mps = 1000.0;
  /// Output origin of EpochResult::position_enu; the anchor when not set.
  std::optional<Eigen::Vector3d> enu_origin_ecef;
  /// Compute the ENU covariance with Marginals (the expensive part of an epoch).
  bool compute_covariance = true;
  CameraOptions camera;
  IntegrityOptions integrity;
  /// The correlated pseudorange errors (multipath, ionosphere and zenith troposphere residuals)
  /// as Gauss-Markov states (factors/correlated_error_factors.h), from SatelliteMeasurement's σ and τ
  /// of each; the pseudorange σ is then the white part alone. false: the caller's σ carries
  /// them (GnssNoiseOptions' inflation).
  bool gnss_error_states = true;
  /// Keyframes that share one ionosphere / troposphere state (τ = 1800 s ≫ their span).
  int atmosphere_block_keyframes = 10;
  /// A satellite's last error state stays in the window after its keyframes leave, so that its
  /// Gauss-Markov chain goes on when the satellite returns, until its correlation with a later
  /// state, exp(−age/τ), falls below this.
  double gnss_error_min_correlation = 1e-4;
  /// Input checks (input_guard.h): a common offset of the pseudoranges against the predicted
  /// receiver clock beyond this is a clock jump (an IMU interval longer than
  /// imu.max_sample_interval_s is a gap, reported and integrated with the gap's noise).
  double clock_jump_threshold_m = 1000.0;
};

class Estimator {
 public:
  explicit Estimator(EstimatorOptions options = {});
  ~Estimator();

  /// Inputs are checked at this boundary (input_guard.h): a sample, frame or
  /// measurement with a non-finite value or a time not after the previous one is dropped, and
  /// the next results say so (status degraded, reason "input: ..."; an epoch whose own time is
  /// not after the previous one is answered with status failed). Nothing throws on bad data.
  void addImu(const factors::ImuSample& sample);
  /// Returns the result of every GNSS epoch: before the window starts, a snapshot fix with
  /// status not initialized; a keyframe, the window's solution (EpochResult::keyframe); an epoch
  /// between keyframes, the IMU prediction from the last keyframe's solution with its
  /// propagated covariance (its GNSS measurements enter the window only with
  /// gnss_between_keyframes, and are solved at the next keyframe). std::optional is
  /// kept for API stability: it is always set.
  std::optional<EpochResult> addGnss(double t_s, const std::vector<factors::SatelliteMeasurement>& meas);
  void addFeatures(double t_s, const std::vector<FeatureObservation>& features);

  bool initialized() const { return window_started_; }
  /// GPS time at which the window started (NaN before), and the first sample's time.
  double initializationTime() const { return init_time_s_; }
  double firstSampleTime() const { return first_imu_t_; }
  const factors::EcefAnchor* anchor() const { return anchor_.get(); }
  const FactorGraph& graph() const { return smoother_.graph(); }
  const Values& values() const { return smoother_.values(); }
  int keyframesInWindow() const { return static_cast<int>(window_.size()); }
  int marginalizations() const { return marginalizations_; }
  int frames() const { return frames_; }
  /// Landmarks (inverse depths) in the window.
  int landmarksInWindow() const { return vision_.inWindow(); }
  /// Landmarks removed so far because one of their factors could not be evaluated at the
  /// window's values (behind a camera, at infinity): see VisionLandmarks::dropInvalid.
  int landmarksDropped() const { return vision_.dropped(); }
  /// The camera frames and what the keyframes took of them.
  CameraFrameStats cameraFrameStats() const { return vision_.frameStats(); }
  /// Measurement factors left out of the marginalization prior because their block's test was
  /// failing (a fault detected and not excluded, e.g. with IntegrityOptions::exclusion off):
  /// marginalized, a fault's effect on the states would outlive its measurements in the window.
  int measurementsDroppedAtMarginalization() const { return measurements_dropped_at_marginalization_; }
  /// IMU factors re-integrated so far (EstimatorOptions::reintegrate_imu).
  int imuReintegrations() const { return imu_reintegrations_; }

 private:
  struct Keyframe {
    std::uint64_t index;
    double t;
    int satellites;
  };
  /// The input guard's notes on r (input_guard.h), with the camera's at a keyframe.
  void finishEpoch(EpochResult& r, std::vector<std::string> notes);
  /// addGnss after the input checks.
  std::optional<EpochResult> processGnss(double t_s, const std::vector<factors::SatelliteMeasurement>& meas);
  void startWindow(double t, const std::vector<factors::SatelliteMeasurement>& meas, const Alignment& alignment);
  /// The epoch before the window or in its yaw-held part: the initializer's answer, and the
  /// window started (again, aligned) when it has an alignment; nullopt: a yaw-held window goes on.
  std::optional<EpochResult> initializeAt(double t, const std::vector<factors::SatelliteMeasurement>& meas);
  /// Forgets the yaw-held window (its states, factors, landmarks; not the IMU samples, the
  /// camera frames or the counts) before the aligned start.
  void forgetWindow();
  /// Whether the GNSS epoch at t starts a keyframe (EstimatorOptions::keyframe_interval_s).
  bool isKeyframeEpoch(double t) const;
  /// In the update of the keyframe that makes the window longer than window_size: what leaves
  /// with the oldest keyframe besides its states (which the lag takes): the GNSS error states
  /// the chains let go, the landmarks anchored in it, and the measurements of an unresolved
  /// fault's blocks (removed, not marginalized).
  void leaveOldest(WindowUpdate& update);
  /// A new WindowUpdate over the window.
  WindowUpdate newUpdate() { return WindowUpdate(smoother_, factor_keyframe_); }
  /// Solves the window (an update that first removes VisionLandmarks::dropInvalid's landmarks);
  /// when the solve ended damped (λ above the undamped range: a step was rejected and λ did not
  /// shrink back) and a landmark became invalid or went past drop_depth_m during it, drops it and
  /// solves once more. Every window solve (the keyframe's, each re-solve after an exclusion)
  /// goes through here, after an unsolved update that changed the window.
  OptimizerResult optimizeWindow();
  /// The integrity step at keyframe k (integrity_options.h): tests, FDE loop, PEB. Fills
  /// r.integrity and, after exclusions, the re-solved estimate and covariance of r. Each round
  /// reads the last solve's system (at its solution) through the smoother's marginals().
  void evaluateIntegrity(std::uint64_t k, EpochResult& r);
  /// Replaces (in update) the measurement factors of these rows of system (the window's) by
  /// ExcludedFactors (integrity_options.h); of a GNSS exclusion, the satellite's error-state
  /// process rows stay.
  void excludeRows(const SparseLinearSystem& system, const std::vector<int>& rows, SensorBlock block,
                   WindowUpdate& update);
  /// Position (ECEF and output ENU), velocity and ENU covariance of keyframe k into r.
  void reportState(std::uint64_t k, EpochResult& r, const Marginals* marginals);
  EpochResult predictBetweenKeyframes(double t, int satellites);
  /// The GNSS epoch at t between keyframes into the window (gnss_between_keyframes), unsolved;
  /// false when the IMU does not cover it.
  bool attachBetweenKeyframes(double t, const std::vector<factors::SatelliteMeasurement>& meas);
  Eigen::MatrixXd positionMap(const SparseLinearSystem& system, std::uint64_t k) const;
  EpochResult solveAndReport(double t, int satellites, std::chrono::steady_clock::time_point t0);
  FactorCounts countFactors() const;
  /// The LM settings of every window solve (the epoch's and the re-solves after exclusions).
  OptimizerParams optimizerParams() const;

  EstimatorOptions opt_;
  // The IMU samples, the pre-integration from the newest keyframe and the IMU factors.
  ImuFactorBuilder imu_;
  double first_imu_t_;
  // Standstill, strapdown propagation and the yaw alignment before the window.
  Initializer initializer_;
  // The window.
  bool window_started_ = false;
  // The window is yaw-held (file comment): the initializer still runs.
  bool yaw_held_ = false;
  double init_time_s_;
  std::unique_ptr<factors::EcefAnchor> anchor_;
  Eigen::Matrix3d R_out_ = Eigen::Matrix3d::Identity();  // anchor ENU → output ENU
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  // The window: factors, values, the lag, and the optimizer kept across keyframes (its system
  // hands its storage on).
  FixedLagSmoother smoother_;
  std::deque<Keyframe> window_;
  std::uint64_t next_index_ = 0;
  int marginalizations_ = 0;
  int frames_ = 0;
  // Vision: buffered frames, feature tracks and landmarks.
  VisionLandmarks vision_;
  // Keyframe of each sensor factor in the window, for the windowed tests.
  FactorKeyframes factor_keyframe_;
  // The GNSS factors, with the correlated error states and their Gauss-Markov chains.
  GnssFactorBuilder gnss_;
  // The last keyframe's joint covariance of [P, Q, V, Y, B] (16 × 16) and its integrity, for the
  // predictions between keyframes.
  Eigen::Matrix<double, 16, 16> last_kf_cov_ = Eigen::Matrix<double, 16, 16>::Zero();
  bool last_kf_cov_valid_ = false;
  EpochResult last_kf_result_;
  // Blocks whose final test failed at the last evaluated keyframe (a fault detected and not
  // excluded): their measurements are dropped, not marginalized, while that lasts.
  std::set<SensorBlock> unresolved_fault_blocks_;
  int measurements_dropped_at_marginalization_ = 0;
  int imu_reintegrations_ = 0;
  // The time of the last GNSS epoch in the window (a keyframe's or one attached between).
  double last_gnss_in_window_t_ = -std::numeric_limits<double>::infinity();
  // The input checks, and what they found since the last keyframe.
  InputGuard input_guard_;
  // The window's clock drift has its prior without Dopplers and no second keyframe's
  // pseudoranges yet (EstimatorOptions::prior_drift_without_doppler_mps).
  bool drift_unmeasured_ = false;
};

}  // namespace imgiv::estimator
