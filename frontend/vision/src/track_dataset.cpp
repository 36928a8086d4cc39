#include "imgiv/vision/track_dataset.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>

#include "imgiv/vision/gyro_integration.h"
#include "imgiv/vision/image_list.h"
#include "imgiv/vision/image_sequence.h"

#include <yaml-cpp/yaml.h>

namespace imgiv::vision {

namespace {

// Nearest-rank percentile (q in [0, 1]); 0 for an empty sample.
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

TrackDatasetOptions datasetTrackOptions(const std::string& dataset_dir) {
  namespace fs = std::filesystem;
  TrackDatasetOptions o;
  const fs::path dir(dataset_dir);
  std::error_code ec;
  for (const char* name : {"imu.csv", "imu0.csv", "imu0/data.csv"})
    if (fs::exists(dir / name, ec)) {
      o.imu_csv = (dir / name).string();
      break;
    }
  const fs::path config = dir / "config.yaml";
  if (fs::exists(config, ec)) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(config.string());
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(config.string() + ": YAML parse error: " + e.what());
    }
    const YAML::Node gen = root["dataset"] ? root["dataset"]["generator"] : YAML::Node();
    if (gen && gen.IsScalar() && gen.as<std::string>() == "imgiv simulate") {
      o.tracker.min_corner_eigenvalue = 1e-3;
      o.tracker.subpixel_half_window = 4;
    }
  }
  return o;
}

bool datasetHasImages(const std::string& dataset_dir) {
  std::error_code ec;
  return std::filesystem::exists(std::filesystem::path(dataset_dir) / "cam0" / "data.csv", ec);
}

TrackDatasetResult trackDatasetImages(const std::string& dataset_dir, const TrackDatasetOptions& options) {
  TrackDatasetResult out;
  out.camera = loadDatasetCamera(dataset_dir);
  const std::vector<ImageEntry> images =
      readEurocImageList((std::filesystem::path(dataset_dir) / "cam0").string());
  std::vector<GyroSample> gyro;
  if (!options.imu_csv.empty()) gyro = readGyroCsv(options.imu_csv);

  FeatureTracker tracker(out.camera, options.tracker);
  std::unordered_map<std::uint64_t, int> length;
  const SequenceSummary s = trackImageSequence(
      images, tracker,
      [&](const FrameResult& r) {
        if (r.skipped) {
          out.skipped.push_back({r.t_ns, r.skip_reason});
        } else {
          for (const TrackedFeature& f : r.features) {
            out.features.push_back({r.t_ns, f.id, f.uv.x(), f.uv.y()});
            ++length[f.id];
          }
        }
        if (options.on_frame) options.on_frame(r);
      },
      gyro.empty() ? nullptr : &gyro, options.gyro_bias);

  TrackDatasetStats& st = out.stats;
  st.frames = s.frames;
  st.tracked_frames = s.frames - s.skipped;
  st.observations = static_cast<long>(out.features.size());
  st.tracks = static_cast<long>(length.size());
  st.mean_features_per_frame =
      st.tracked_frames > 0 ? static_cast<double>(st.observations) / st.tracked_frames : 0.0;
  std::vector<double> lengths;
  lengths.reserve(length.size());
  for (const auto& [id, n] : length) lengths.push_back(n);
  st.median_track_length = median(lengths);
  st.time_ms_median = percentile(s.frame_time_ms, 0.5);
  st.time_ms_p99 = percentile(s.frame_time_ms, 0.99);
  st.cpu_ms_median = percentile(s.frame_cpu_ms, 0.5);
  st.cpu_ms_p99 = percentile(s.frame_cpu_ms, 0.99);
  return out;
}

}  // namespace imgiv::vision
