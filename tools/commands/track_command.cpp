// imgiv track DATASET: the vision front end over a dataset's images (EuRoC layout
// cam0/data.csv + cam0/data/*.png), writing cam0/features.csv (t_ns,feature_id,u,v).
// A thin client of imgiv::vision::trackDatasetImages, which `imgiv run` uses in memory.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "command_registry.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/track_dataset.h"

namespace {

namespace fs = std::filesystem;
using namespace imgiv::vision;

struct TrackOptions {
  std::string dataset;
  std::string out;
  int max_features = 150;
  double min_distance_px = 30.0;
  double min_corner_eigenvalue = -1.0;  // < 0: as datasetTrackOptions says
  int subpixel_half_window = -1;
  bool gyro = false;
  bool no_gyro = false;
  std::string imu;
  int threads = 1;
  bool quiet = false;
};

std::string findImu(const fs::path& dataset) {
  for (const char* name : {"imu.csv", "imu0.csv", "imu0/data.csv"})
    if (fs::exists(dataset / name)) return (dataset / name).string();
  throw std::runtime_error(dataset.string() + ": --gyro needs imu.csv, imu0.csv or imu0/data.csv (or --imu FILE)");
}

int run(const TrackOptions& o) {
  cv::setNumThreads(o.threads);
  const fs::path dataset(o.dataset);
  TrackDatasetOptions topt = datasetTrackOptions(o.dataset);  // what imgiv run uses
  topt.tracker.max_features = o.max_features;
  topt.tracker.min_distance_px = o.min_distance_px;
  if (o.min_corner_eigenvalue >= 0.0) topt.tracker.min_corner_eigenvalue = o.min_corner_eigenvalue;
  if (o.subpixel_half_window >= 0) topt.tracker.subpixel_half_window = o.subpixel_half_window;
  if (!o.imu.empty()) topt.imu_csv = o.imu;
  else if (o.gyro) topt.imu_csv = findImu(dataset);
  else if (o.no_gyro) topt.imu_csv.clear();
  topt.on_frame = [](const FrameResult& r) {
    if (r.skipped) std::cerr << "imgiv track: skipped frame " << r.t_ns << ": " << r.skip_reason << "\n";
  };
  const TrackDatasetResult res = trackDatasetImages(o.dataset, topt);
  if (res.stats.frames == 0) throw std::runtime_error((dataset / "cam0/data.csv").string() + ": no images listed");

  const std::string out = o.out.empty() ? (dataset / "cam0" / "features.csv").string() : o.out;
  writeFeaturesCsv(out, res.features);
  if (!o.quiet) {
    const TrackDatasetStats& s = res.stats;
    std::cout << "imgiv track: " << res.camera->modelName() << " " << res.camera->width() << "x"
              << res.camera->height() << ", " << s.frames << " frames (" << res.skipped.size() << " skipped), "
              << s.observations << " observations, " << s.mean_features_per_frame << " features/frame, "
              << s.tracks << " tracks, median track length " << s.median_track_length << " frames\n"
              << "imgiv track: time per frame median " << s.time_ms_median << " ms, p99 " << s.time_ms_p99
              << " ms (wall); CPU median " << s.cpu_ms_median << " ms, p99 " << s.cpu_ms_p99 << " ms; "
              << o.threads << " OpenCV thread(s); gyro-aided: " << (topt.imu_csv.empty() ? "no" : topt.imu_csv)
              << ", corner floor " << topt.tracker.min_corner_eigenvalue << ", sub-pixel half-window "
              << topt.tracker.subpixel_half_window << "\n"
              << "imgiv track: wrote " << out << "\n";
  }
  return res.stats.tracked_frames > 0 ? 0 : 1;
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
  app.add_option("--min-corner-eigenvalue", o->min_corner_eigenvalue,
                 "Absolute floor on a new corner's strength (cv::cornerMinEigenVal units; 0: off; "
                 "1e-3 rejects the noise corners of flat, rendered images; default: 1e-3 for "
                 "imgiv simulate datasets, else 0)");
  app.add_option("--subpixel", o->subpixel_half_window,
                 "Refine new corners over this half-window with cv::cornerSubPix (0: off; default: 4 "
                 "for imgiv simulate datasets, else 0)");
  app.add_flag("--gyro", o->gyro,
               "Gyro-aided flow prediction from DATASET's IMU file (the default when it has one)");
  app.add_flag("--no-gyro", o->no_gyro, "No gyro-aided flow prediction");
  app.add_option("--imu", o->imu, "IMU CSV for the gyro-aided prediction (EuRoC order)");
  app.add_option("--threads", o->threads, "OpenCV worker threads (1: the tracker on one core)")
      ->default_val(1)
      ->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", o->quiet, "No summary on stdout");
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kTrack{"track", "Track features in a dataset's images (vision front end)", setup};

}  // namespace
