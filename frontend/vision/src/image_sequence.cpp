#include "imgiv/vision/image_sequence.h"

#include <filesystem>
#include <optional>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

namespace imgiv::vision {

std::unique_ptr<CameraModel> loadDatasetCamera(const std::string& dataset_dir) {
  namespace fs = std::filesystem;
  const fs::path config = fs::path(dataset_dir) / "config.yaml";
  if (fs::exists(config)) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(config.string());
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(config.string() + ": YAML parse error: " + e.what());
    }
    if (root["cam0"]) return loadCameraModel(config.string());
  }
  const fs::path sensor = fs::path(dataset_dir) / "cam0" / "sensor.yaml";
  if (fs::exists(sensor)) return loadCameraModel(sensor.string());
  throw std::runtime_error(dataset_dir + ": no camera: neither config.yaml with a cam0 section nor cam0/sensor.yaml");
}

SequenceSummary trackImageSequence(const std::vector<ImageEntry>& images, FeatureTracker& tracker,
                                   const std::function<void(const FrameResult&)>& on_frame,
                                   const std::vector<GyroSample>* gyro,
                                   const Eigen::Vector3d& gyro_bias) {
  SequenceSummary summary;
  std::optional<std::int64_t> last_tracked;
  for (const ImageEntry& e : images) {
    ++summary.frames;
    FrameResult r;
    std::error_code ec;
    if (!std::filesystem::exists(e.path, ec)) {
      r = tracker.skip(e.t_ns, "missing image " + e.path);
    } else {
      const cv::Mat img = cv::imread(e.path, cv::IMREAD_UNCHANGED);
      if (img.empty()) {
        r = tracker.skip(e.t_ns, "unreadable image " + e.path);
      } else {
        std::optional<Eigen::Matrix3d> R;
        if (gyro && !gyro->empty() && last_tracked)
          R = integrateGyro(*gyro, *last_tracked, e.t_ns, gyro_bias);
        r = tracker.track(e.t_ns, img, R);
      }
    }
    if (r.skipped) {
      ++summary.skipped;
      summary.skip_messages.push_back(std::to_string(e.t_ns) + ": " + r.skip_reason);
    } else {
      last_tracked = e.t_ns;
      summary.observations += static_cast<long>(r.features.size());
      summary.frame_time_ms.push_back(r.stats.time_ms);
      summary.frame_cpu_ms.push_back(r.stats.cpu_ms);
    }
    if (on_frame) on_frame(r);
  }
  return summary;
}

std::vector<FeatureObservation> trackDataset(const std::string& dataset_dir,
                                             const TrackerOptions& options,
                                             SequenceSummary* summary) {
  std::shared_ptr<const CameraModel> camera = loadDatasetCamera(dataset_dir);
  const std::vector<ImageEntry> images =
      readEurocImageList((std::filesystem::path(dataset_dir) / "cam0").string());
  FeatureTracker tracker(camera, options);
  std::vector<FeatureObservation> rows;
  const SequenceSummary s = trackImageSequence(images, tracker, [&](const FrameResult& r) {
    for (const TrackedFeature& f : r.features) rows.push_back({r.t_ns, f.id, f.uv.x(), f.uv.y()});
  });
  if (summary) *summary = s;
  return rows;
}

}  // namespace imgiv::vision
