#pragma once
// The dataset runner: a thin client of Estimator over a dataset folder
// (docs/dataset-format.md: config.yaml, imu.csv, gnss/obs.rnx, gnss/nav.rnx). It reads the
// calibration (IMU noise, gravity, GNSS noise model) from config.yaml, feeds the IMU and the
// GNSS epochs in time order, and writes epochs.csv, trajectory.tum and summary.json.
// groundtruth.csv, when present, is read by the evaluation only (after the estimator has
// produced each epoch; never passed to it). imgiv's own SPP (gnss::SppSolver, RAIM on) runs on
// the same epochs as the baseline and as the approximate position of the atmospheric models.
#include <functional>
#include <string>
#include <vector>

#include "imgiv/estimator/estimator.h"
#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/app/integrity_summary.h"

namespace imgiv::app {

struct RunOptions {
  std::string dataset;
  std::string out_dir;  // empty: write nothing
  estimator::EstimatorOptions estimator;
  estimator::GnssNoiseOptions gnss;
  bool read_config_noise = true;  // take IMU/GNSS noise and gravity from config.yaml
  /// Without config.yaml, or with one of its noise keys missing, take the defaults of
  /// `estimator` and `gnss` (imgiv run --defaults); otherwise that is an error naming it.
  bool defaults = false;
  /// cam0 of config.yaml with cam0/features.csv, or without it the images (cam0/data.csv)
  /// tracked by the vision front end.
  bool use_vision = true;
  double max_duration_s = 0.0;    // > 0: stop after this many seconds of data
  /// Also worst_directions.csv: per keyframe, the monitor's worst IMU fault direction
  /// (IntegrityReport::imu_worst; docs/dataset-format.md).
  bool worst_directions = false;
  /// A simulated GNSS outage [s from the first IMU sample]: the epochs in [start, end) reach the
  /// estimator with no measurements (end ≤ start: none; end infinite: none from start on, as
  /// `imgiv run --no-gnss-after` sets it).
  double outage_start_s = 0.0, outage_end_s = 0.0;
  std::function<void(double fraction)> progress;
  /// Taps between the files and the estimator, in feed order (tests inject degenerate
  /// conditions with them; an application can filter). A filter may change its input in place
  /// and returns false to leave it out; a GNSS epoch left out gets no row.
  std::function<bool(factors::ImuSample& sample)> imu_filter;
  std::function<bool(double& t, std::vector<estimator::FeatureObservation>& features)> features_filter;
  std::function<bool(double& t, std::vector<factors::SatelliteMeasurement>& meas)> gnss_filter;
  /// Every result, with the truth ENU position at its time when there is one (else nullptr);
  /// the SPP's answers while the yaw is unobservable among them (status degraded, reason
  /// starting "yaw unobservable").
  std::function<void(const estimator::EpochResult& result, const Eigen::Vector3d* truth_enu)> on_epoch;
  /// After every result, the estimator itself (its window's graph and values), for diagnostics
  /// that look inside the window (tools/window_dump).
  std::function<void(const estimator::Estimator& est, const estimator::EpochResult& result)> on_window;
};

/// Error statistics of one solution over the evaluated epochs [m].
struct ErrorStats {
  int epochs = 0;
  double h_mean = 0, h_rms = 0, h_p95 = 0, h_max = 0;
  double v_mean = 0, v_rms = 0, v_p95 = 0, v_max = 0;
};

struct RunSummary {
  int gnss_epochs = 0;
  int output_epochs = 0;      // one per GNSS epoch read
  int keyframes = 0;
  int evaluated_epochs = 0;  // initialized, with truth
  int ok = 0, degraded = 0, not_initialized = 0, failed = 0;
  bool has_truth = false;
  /// The origin of every ENU output: config.yaml's truth.origin_ecef_m ("config"), else the
  /// recording's first SPP fix ("first SPP fix"), else its RINEX header's APPROX POSITION XYZ.
  Eigen::Vector3d enu_origin_ecef = Eigen::Vector3d::Zero();
  std::string enu_origin_source;
  std::string vision_source = "none";  // "features" (cam0/features.csv), "images" (tracked), "none"
  int skipped_frames = 0;              // images the tracker reported and skipped
  int landmarks_dropped = 0;           // landmarks behind a camera removed (Estimator::landmarksDropped)
  /// What the keyframes took of the camera frames (VisionLandmarks::frameStats); the frames not
  /// taken are those between keyframes (not used, as the GNSS epochs between them).
  estimator::CameraFrameStats camera_frames;
  long long vision_factor_sum = 0;     // vision factors in the window, summed over the keyframes
  double init_time_s = 0;    // from the first IMU sample to the window start
  ErrorStats smoother;
  ErrorStats spp;            // SPP at the epochs of `smoother` where it has a valid fix
  ErrorStats smoother_where_spp;  // the smoother at those same epochs
  double nees_mean = 0;      // mean of eᵀ P⁻¹ e, 3-D ENU position
  double frac_e_3sigma = 0, frac_n_3sigma = 0, frac_u_3sigma = 0;
  double solve_p50_s = 0, solve_p99_s = 0, solve_max_s = 0;  // over the solved keyframes
  double wall_time_s = 0;
  int marginalizations = 0;
  int measurements_dropped_at_marginalization = 0;  // Estimator::measurementsDroppedAtMarginalization
  int imu_reintegrations = 0;  // IMU factors integrated again (Estimator::imuReintegrations)
  bool integrity_enabled = false;
  IntegritySummary integrity;
  /// The epochs before the yaw was aligned (status degraded, "yaw unobservable"), apart from
  /// the smoother's figures above: their count, errors against the truth and their bound's
  /// accounting. yaw_held_epochs of them are the estimator's yaw-held window's (estimator.h,
  /// "Held yaw"), the others the SPP's with RAIM (app/src/yaw_unobservable_solution.h).
  int yaw_unobservable_epochs = 0;
  int yaw_held_epochs = 0;
  ErrorStats yaw_unobservable;
  IntegritySummary yaw_unobservable_integrity;
};

/// The reason with which an epoch before the yaw is aligned begins: the SPP's answer, or the
/// yaw-held window's (estimator::kYawHeldReason).
inline constexpr const char* kYawUnobservablePrefix = "yaw unobservable:";
/// Whether a result (RunOptions::on_epoch) is such an answer, not the aligned smoother's.
bool answeredBeforeYawAlignment(const estimator::EpochResult& r);

/// Runs the dataset; throws std::runtime_error naming the file on a read error.
RunSummary runDataset(const RunOptions& options);

/// The JSON text of a summary.
std::string toJson(const RunSummary& s);

}  // namespace imgiv::app
