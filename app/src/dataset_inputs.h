#pragma once
// What the dataset runner reads from a dataset folder besides the sensor streams
// (docs/dataset-format.md): config.yaml (noise, file names, the truth's output frame), the
// camera frames lifted to the unit plane, and the ground truth, which is for the evaluation only.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "imgiv/app/dataset_runner.h"

namespace imgiv::app {

struct DatasetConfig {
  estimator::EstimatorOptions estimator;
  estimator::GnssNoiseOptions gnss;
  std::string obs_path, imu_path;
  /// gnss.navigation: one file or a list (a replay's recording has one a constellation).
  std::vector<std::string> nav_paths;
  /// truth.origin_ecef_m: the origin of the output ENU frame (not a state of the truth), and the
  /// yaw from the simulator's w frame to ENU there.
  std::optional<Eigen::Vector3d> origin;
  double yaw_w_to_enu = 0.0;
  /// config.yaml's cam0 section (undefined when there is none): the camera model.
  YAML::Node cam0;
};

/// RunOptions' estimator and GNSS noise options, with config.yaml's noise over them when
/// ro.read_config_noise; throws std::runtime_error naming config.yaml when it does not parse.
/// With `gnss.source: recorded` (a replay dataset) the GNSS noise is the documented u-blox-class
/// model (estimator::recordedReceiverNoise; clock 1e-19 s²/s, 4e-19 s²/s³) with the values of
/// gnss.receiver_noise over it; the GnssNoiseOptions defaults, the simulator's σ, are never used
/// for it (unless ro.read_config_noise is off: RunOptions' values are used).
DatasetConfig readDatasetConfig(const RunOptions& ro);

/// The frames of cam0/features.csv (or of the images tracked in memory when there is none),
/// each feature lifted to the unit plane with the projection Jacobian there.
struct CameraFrames {
  std::vector<std::pair<double, std::vector<estimator::FeatureObservation>>> frames;
  std::string source = "none";  // "features", "images" or "none"
  int skipped_frames = 0;       // images the tracker reported and skipped
};

/// The camera frames of the dataset when use_vision and config.yaml has a cam0 (`cam0`, from
/// DatasetConfig); sets camera.enabled, T_imu_cam, the focal lengths and σ_px of `camera` from
/// its model then.
CameraFrames loadCameraFrames(const std::filesystem::path& dir, const YAML::Node& cam0, bool use_vision,
                              estimator::CameraOptions& camera);

/// groundtruth.csv in the output ENU frame, linearly interpolated.
class Truth {
 public:
  /// Empty when there is no groundtruth.csv or no origin.
  Truth(const std::filesystem::path& dir, const std::optional<Eigen::Vector3d>& origin, double yaw_w_to_enu);
  bool empty() const { return rows_.empty(); }
  /// The position at t, or nullopt outside the truth's span.
  std::optional<Eigen::Vector3d> at(double t) const;

 private:
  struct Row {
    double t;
    Eigen::Vector3d p;
  };
  std::vector<Row> rows_;
};

}  // namespace imgiv::app
