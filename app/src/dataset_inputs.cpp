#include "dataset_inputs.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <span>
#include <stdexcept>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "imgiv/core/geodesy.h"
#include "imgiv/sim/dataset_csv.h"
#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/track_dataset.h"

namespace imgiv::app {
namespace fs = std::filesystem;

namespace {

constexpr double kC = geodesy::kSpeedOfLight;
// A TCXO receiver clock's process noise [s²/s, s²/s³]: round numbers, an assumption.
constexpr double kRecordedClockQBias = 1.0e-19;
constexpr double kRecordedClockQDrift = 4.0e-19;
// The noise keys of the gnss section that readGnssNoise reads and a simulated dataset states.
constexpr const char* kGnssNoiseKeys[] = {
    "pseudorange_sigma_a_m", "pseudorange_sigma_b_m", "multipath_sigma_m", "multipath_correlation_s",
    "doppler_sigma_a_mps", "doppler_sigma_b_mps", "troposphere_zenith_residual_m", "troposphere_correlation_s",
    "ionosphere_relative_residual", "ionosphere_correlation_s", "receiver_clock_q_bias_s2_per_s",
    "receiver_clock_q_drift_s2_per_s3"};
constexpr const char* kImuNoiseKeys[] = {"accelerometer_noise_density", "accelerometer_random_walk",
                                         "gyroscope_noise_density", "gyroscope_random_walk"};

YAML::Node loadYaml(const fs::path& path) {
  try {
    return YAML::LoadFile(path.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

void readImuNoise(const YAML::Node& imu, estimator::EstimatorOptions& eo) {
  eo.imu.accel_noise_density = imu["accelerometer_noise_density"].as<double>(eo.imu.accel_noise_density);
  eo.imu.accel_random_walk = imu["accelerometer_random_walk"].as<double>(eo.imu.accel_random_walk);
  eo.imu.gyro_noise_density = imu["gyroscope_noise_density"].as<double>(eo.imu.gyro_noise_density);
  eo.imu.gyro_random_walk = imu["gyroscope_random_walk"].as<double>(eo.imu.gyro_random_walk);
  eo.gravity_magnitude = imu["gravity_magnitude"].as<double>(eo.gravity_magnitude);
}

void readGnssNoise(const YAML::Node& g, estimator::GnssNoiseOptions& go, estimator::EstimatorOptions& eo) {
  go.elevation_mask_deg = g["elevation_mask_deg"].as<double>(go.elevation_mask_deg);
  go.code_sigma_a_m = g["pseudorange_sigma_a_m"].as<double>(go.code_sigma_a_m);
  go.code_sigma_b_m = g["pseudorange_sigma_b_m"].as<double>(go.code_sigma_b_m);
  go.code_cn0_coefficient_m2hz = g["pseudorange_cn0_coefficient_m2hz"].as<double>(go.code_cn0_coefficient_m2hz);
  go.cn0_mask_dbhz = g["cn0_mask_dbhz"].as<double>(go.cn0_mask_dbhz);
  go.multipath_sigma_m = g["multipath_sigma_m"].as<double>(go.multipath_sigma_m);
  go.tropo_zenith_sigma_m = g["troposphere_zenith_residual_m"].as<double>(go.tropo_zenith_sigma_m);
  go.iono_relative_sigma = g["ionosphere_relative_residual"].as<double>(go.iono_relative_sigma);
  go.multipath_tau_s = g["multipath_correlation_s"].as<double>(go.multipath_tau_s);
  go.iono_tau_s = g["ionosphere_correlation_s"].as<double>(go.iono_tau_s);
  go.tropo_tau_s = g["troposphere_correlation_s"].as<double>(go.tropo_tau_s);
  go.doppler_sigma_a_mps = g["doppler_sigma_a_mps"].as<double>(go.doppler_sigma_a_mps);
  go.doppler_sigma_b_mps = g["doppler_sigma_b_mps"].as<double>(go.doppler_sigma_b_mps);
  // The receiver clock's process noise is stated in s²/s and s²/s³, the estimator's in metres.
  eo.clock_q_bias_m2_per_s = g["receiver_clock_q_bias_s2_per_s"].as<double>(eo.clock_q_bias_m2_per_s / (kC * kC)) * kC * kC;
  eo.clock_q_drift_m2_per_s3 =
      g["receiver_clock_q_drift_s2_per_s3"].as<double>(eo.clock_q_drift_m2_per_s3 / (kC * kC)) * kC * kC;
}

// A recorded GNSS (a replay dataset): the documented noise of a u-blox-class receiver
// (estimator::recordedReceiverNoise, and the TCXO clock below), with gnss.receiver_noise's
// values over it, never the simulator's σ. A key of gnss.receiver_noise that is not one of these
// or not a number is an error naming it.
void readReceiverNoise(const fs::path& config, const YAML::Node& g, estimator::GnssNoiseOptions& go,
                       estimator::EstimatorOptions& eo) {
  static const std::set<std::string> kKeys = [] {
    std::set<std::string> keys(std::begin(kGnssNoiseKeys), std::end(kGnssNoiseKeys));
    keys.insert({"pseudorange_cn0_coefficient_m2hz", "cn0_mask_dbhz", "elevation_mask_deg"});
    return keys;
  }();
  const double correlated = go.correlated_inflation, atmosphere = go.atmosphere_inflation, glonass = go.glonass_factor;
  go = estimator::recordedReceiverNoise();
  go.correlated_inflation = correlated;
  go.atmosphere_inflation = atmosphere;
  go.glonass_factor = glonass;
  eo.clock_q_bias_m2_per_s = kRecordedClockQBias * kC * kC;
  eo.clock_q_drift_m2_per_s3 = kRecordedClockQDrift * kC * kC;
  if (g["elevation_mask_deg"]) go.elevation_mask_deg = g["elevation_mask_deg"].as<double>();
  const YAML::Node n = g["receiver_noise"];
  if (!n) return;
  if (!n.IsMap()) throw std::runtime_error(config.string() + ": gnss.receiver_noise: not a map");
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!kKeys.count(k)) throw std::runtime_error(config.string() + ": gnss.receiver_noise." + k + ": unknown key");
    try {
      (void)kv.second.as<double>();
    } catch (const std::exception&) {
      throw std::runtime_error(config.string() + ": gnss.receiver_noise." + k + ": not a number");
    }
  }
  readGnssNoise(n, go, eo);
}

// Without --defaults (RunOptions::defaults) every key the runner reads from a section must be
// there: a key left out would silently be the simulator's value.
void requireKeys(const fs::path& config, const YAML::Node& y, const char* section,
                 std::span<const char* const> keys) {
  const YAML::Node node = y[section];
  std::string missing;
  for (const char* k : keys)
    if (!node || !node[k]) missing += std::string(missing.empty() ? "" : ", ") + section + "." + k;
  if (!missing.empty())
    throw std::runtime_error(config.string() + ": missing " + missing +
                             " (state them, or run with --defaults to take imgiv's defaults)");
}

void requireNoiseKeys(const fs::path& config, const YAML::Node& y, bool recorded) {
  requireKeys(config, y, "imu", kImuNoiseKeys);
  if (recorded) return;  // a recorded receiver's defaults are documented (readReceiverNoise)
  requireKeys(config, y, "gnss", kGnssNoiseKeys);
}

}  // namespace

DatasetConfig readDatasetConfig(const RunOptions& ro) {
  const fs::path dir(ro.dataset);
  DatasetConfig c;
  c.estimator = ro.estimator;
  c.gnss = ro.gnss;
  c.obs_path = (dir / "gnss/obs.rnx").string();
  c.nav_paths = {(dir / "gnss/nav.rnx").string()};
  c.imu_path = (dir / "imu.csv").string();
  const fs::path config = dir / "config.yaml";
  if (!fs::exists(config)) {
    if (ro.defaults) return c;
    throw std::runtime_error(config.string() + ": missing (a dataset states its sensors' noise in config.yaml, "
                             "docs/dataset-format.md; run with --defaults to take imgiv's defaults)");
  }
  const YAML::Node y = loadYaml(config);
  const bool recorded = y["gnss"] && y["gnss"]["source"] && y["gnss"]["source"].as<std::string>() == "recorded";
  if (ro.read_config_noise && !ro.defaults) requireNoiseKeys(config, y, recorded);
  if (ro.read_config_noise && y["imu"]) readImuNoise(y["imu"], c.estimator);
  if (y["gnss"]) {
    const YAML::Node g = y["gnss"];
    if (g["observations"]) c.obs_path = (dir / g["observations"].as<std::string>()).string();
    if (g["navigation"] && g["navigation"].IsSequence()) {
      c.nav_paths.clear();
      for (const YAML::Node& n : g["navigation"]) c.nav_paths.push_back((dir / n.as<std::string>()).string());
    } else if (g["navigation"]) {
      c.nav_paths = {(dir / g["navigation"].as<std::string>()).string()};
    }
    if (ro.read_config_noise && recorded) readReceiverNoise(config, g, c.gnss, c.estimator);
    else if (ro.read_config_noise) readGnssNoise(g, c.gnss, c.estimator);
  }
  if (y["truth"] && y["truth"]["origin_ecef_m"]) {
    const auto o = y["truth"]["origin_ecef_m"].as<std::vector<double>>();
    if (o.size() == 3) c.origin = Eigen::Vector3d(o[0], o[1], o[2]);
    c.yaw_w_to_enu = y["truth"]["yaw_w_to_enu_rad"].as<double>(0.0);
  }
  if (y["cam0"]) c.cam0 = y["cam0"];
  return c;
}

CameraFrames loadCameraFrames(const fs::path& dir, const YAML::Node& cam0, bool use_vision,
                              estimator::CameraOptions& cam) {
  CameraFrames out;
  const fs::path features_path = dir / "cam0/features.csv";
  if (!use_vision || !cam0) return out;
  // The model lifts the distorted pixels of features.csv to the unit plane. Without a features
  // file, the vision front end tracks the images (cam0/data.csv) in memory.
  std::shared_ptr<const vision::CameraModel> camera;
  std::vector<vision::FeatureObservation> rows;
  if (fs::exists(features_path)) {
    camera = vision::loadCameraModel(cam0);
    rows = vision::readFeaturesCsv(features_path.string());
    out.source = "features";
  } else if (vision::datasetHasImages(dir.string())) {
    vision::TrackDatasetResult tracked = vision::trackDatasetImages(dir.string(), vision::datasetTrackOptions(dir.string()));
    camera = tracked.camera;
    rows = std::move(tracked.features);
    out.source = "images";
    out.skipped_frames = static_cast<int>(tracked.skipped.size());
  }
  if (!camera) return out;
  const std::vector<double> k = camera->parameters();
  cam.enabled = true;
  cam.T_imu_cam = Pose3(Rot3(Eigen::Matrix3d(camera->R_imu_cam())), camera->t_imu_cam());
  // Focal lengths: the first two intrinsics (fx, fy; MEI's gamma1, gamma2).
  cam.fx = k.at(0);
  cam.fy = k.at(1);
  if (camera->sigmaPx() > 0.0) cam.sigma_px = camera->sigmaPx();
  for (const auto& r : rows) {
    const double tf = static_cast<double>(r.t_ns) * 1e-9;
    if (out.frames.empty() || out.frames.back().first != tf)
      out.frames.emplace_back(tf, std::vector<estimator::FeatureObservation>{});
    Eigen::Vector2d xy, uv;
    Eigen::Matrix<double, 2, 3> H;
    if (!camera->liftToUnitPlane(Eigen::Vector2d(r.u, r.v), &xy)) continue;
    // The projection's Jacobian at the lifted point maps the pixel noise to the unit plane.
    if (!camera->project(xy.homogeneous(), &uv, &H)) continue;
    out.frames.back().second.push_back({static_cast<std::int64_t>(r.feature_id), xy, H.leftCols<2>()});
  }
  return out;
}

Truth::Truth(const fs::path& dir, const std::optional<Eigen::Vector3d>& origin, double yaw_w_to_enu) {
  const fs::path gt_path = dir / "groundtruth.csv";
  if (!fs::exists(gt_path) || !origin) return;
  const std::vector<sim::GroundTruthRow> gt = sim::readGroundTruthCsv(gt_path.string());
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw_w_to_enu, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  rows_.reserve(gt.size());
  for (const sim::GroundTruthRow& row : gt) rows_.push_back({static_cast<double>(row.t_ns) * 1e-9, Rz * row.p_w});
}

std::optional<Eigen::Vector3d> Truth::at(double t) const {
  auto it = std::lower_bound(rows_.begin(), rows_.end(), t, [](const Row& r, double x) { return r.t < x; });
  if (it == rows_.end() || it == rows_.begin()) {
    if (it != rows_.end() && std::fabs(it->t - t) < 1e-6) return it->p;
    return std::nullopt;
  }
  const Row& b = *it;
  const Row& a = *(it - 1);
  const double s = (t - a.t) / (b.t - a.t);
  return Eigen::Vector3d((1 - s) * a.p + s * b.p);
}

}  // namespace imgiv::app
