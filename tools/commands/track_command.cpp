// imgiv track DATASET: the vision front end over a dataset's images (EuRoC layout
// cam0/data.csv + cam0/data/*.png), writing cam0/features.csv (t_ns,feature_id,u,v).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "command_registry.h"
#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/image_sequence.h"

namespace {

namespace fs = std::filesystem;
using namespace imgiv::vision;

struct TrackOptions {
  std::string dataset;
  std::string out;
  int max_features = 150;
  double min_distance_px = 30.0;
  bool gyro = false;
  std::string imu;
  int threads = 1;
  bool quiet = false;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

std::string findImu(const fs::path& dataset) {
  for (const char* name : {"imu.csv", "imu0.csv", "imu0/data.csv"})
    if (fs::exists(dataset / name)) return (dataset / name).string();
  throw std::runtime_error(dataset.string() + ": --gyro needs imu.csv, imu0.csv or imu0/data.csv (or --imu FILE)");
}

int run(const TrackOptions& o) {
  cv::setNumThreads(o.threads);
  const fs::path dataset(o.dataset);
  const fs::path cam_dir = dataset / "cam0";
  std::shared_ptr<const CameraModel> camera = loadDatasetCamera(o.dataset);
  const std::vector<ImageEntry> images = readEurocImageList(cam_dir.string());
  if (images.empty()) throw std::runtime_error((cam_dir / "data.csv").string() + ": no images listed");

  TrackerOptions topt;
  topt.max_features = o.max_features;
  topt.min_distance_px = o.min_distance_px;
  FeatureTracker tracker(camera, topt);

  std::vector<GyroSample> gyro;
  if (o.gyro || !o.imu.empty()) gyro = readGyroCsv(o.imu.empty() ? findImu(dataset) : o.imu);

  const std::string out = o.out.empty() ? (cam_dir / "features.csv").string() : o.out;
  FeaturesCsvWriter writer(out);
  const SequenceSummary s = trackImageSequence(
      images, tracker,
      [&](const FrameResult& r) {
        if (r.skipped) {
          std::cerr << "imgiv track: skipped frame " << r.t_ns << ": " << r.skip_reason << "\n";
          return;
        }
        for (const TrackedFeature& f : r.features) writer.write({r.t_ns, f.id, f.uv.x(), f.uv.y()});
      },
      gyro.empty() ? nullptr : &gyro);
  writer.close();
  if (!o.quiet) {
    const int tracked = s.frames - s.skipped;
    std::cout << "imgiv track: " << camera->modelName() << " " << camera->width() << "x"
              << camera->height() << ", " << s.frames << " frames (" << s.skipped << " skipped), "
              << s.observations << " observations, "
              << (tracked > 0 ? static_cast<double>(s.observations) / tracked : 0.0)
              << " features/frame, " << tracker.nextId() << " tracks\n"
              << "imgiv track: time per frame median " << percentile(s.frame_time_ms, 0.5)
              << " ms, p99 " << percentile(s.frame_time_ms, 0.99) << " ms (wall); CPU median "
              << percentile(s.frame_cpu_ms, 0.5) << " ms, p99 " << percentile(s.frame_cpu_ms, 0.99)
              << " ms; " << o.threads << " OpenCV thread(s)\n"
              << "imgiv track: wrote " << out << "\n";
  }
  return s.frames > s.skipped ? 0 : 1;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<TrackOptions>();
  app.add_option("dataset", o->dataset, "Dataset folder (cam0/data.csv, cam0/data/*.png, config.yaml or cam0/sensor.yaml)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", o->out, "Features CSV to write (default DATASET/cam0/features.csv)");
  app.add_option("--max-features", o->max_features, "Maximum number of tracked features")
      ->default_val(150)
      ->check(CLI::PositiveNumber);
  app.add_option("--min-distance", o->min_distance_px, "Minimum distance between features [px]")
      ->default_val(30.0);
  app.add_flag("--gyro", o->gyro, "Gyro-aided flow prediction from DATASET's IMU file");
  app.add_option("--imu", o->imu, "IMU CSV for the gyro-aided prediction (EuRoC order)");
  app.add_option("--threads", o->threads, "OpenCV worker threads (1: the tracker on one core)")
      ->default_val(1)
      ->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", o->quiet, "No summary on stdout");
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kTrack{"track", "Track features in a dataset's images (vision front end)", setup};

}  // namespace
