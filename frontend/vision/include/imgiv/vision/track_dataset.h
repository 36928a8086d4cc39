#pragma once
// The vision front end over a dataset folder, in memory: what `imgiv track` writes to
// cam0/features.csv and what `imgiv run` uses when a dataset has images but no features file.
//
// Layout (EuRoC): DATASET/cam0/data.csv ("#timestamp [ns],filename") + DATASET/cam0/data/*.png;
// the camera from DATASET/config.yaml (cam0 section) or DATASET/cam0/sensor.yaml
// (loadDatasetCamera). Bad frames (missing, unreadable, wrong size, featureless, time not
// increasing) are skipped and listed; the tracker goes on from the last good frame.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/features_csv.h"

namespace imgiv::vision {

struct TrackDatasetOptions {
  TrackerOptions tracker;
  // Gyro-aided flow prediction from an IMU CSV in EuRoC column order (t_ns, w_xyz, a_xyz);
  // empty: none. gyro_bias is subtracted from the rates.
  std::string imu_csv;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  // Called for every frame, skipped ones included (progress, or writing as we go).
  std::function<void(const FrameResult&)> on_frame;
};

struct SkippedFrame {
  std::int64_t t_ns = 0;
  std::string reason;
};

struct TrackDatasetStats {
  int frames = 0;                    // listed in cam0/data.csv
  int tracked_frames = 0;            // frames - skipped
  long observations = 0;             // rows of features
  long tracks = 0;                   // distinct feature ids
  double mean_features_per_frame = 0.0;  // over tracked frames
  double median_track_length = 0.0;      // frames per track, over all tracks
  double time_ms_median = 0.0, time_ms_p99 = 0.0;  // wall time of FeatureTracker::track
  double cpu_ms_median = 0.0, cpu_ms_p99 = 0.0;    // CPU time of the tracking thread
};

struct TrackDatasetResult {
  std::shared_ptr<const CameraModel> camera;  // as loaded from the dataset
  // The rows of cam0/features.csv: time (as in data.csv), feature id, distorted pixel (u, v);
  // by time, then in the tracker's feature order within a frame.
  std::vector<FeatureObservation> features;
  std::vector<SkippedFrame> skipped;
  TrackDatasetStats stats;
};

// Throws std::runtime_error (file, field) when the camera or cam0/data.csv cannot be read;
// bad images are never exceptions, they are skipped frames.
TrackDatasetResult trackDatasetImages(const std::string& dataset_dir,
                                      const TrackDatasetOptions& options = {});

// The options `imgiv run` should use for a dataset folder: the defaults (VINS-like), plus
//  * the gyro-aided prediction from the dataset's IMU file when there is one (imu.csv,
//    imu0.csv or imu0/data.csv, EuRoC column order; no bias subtracted);
//  * for frames rendered by `imgiv simulate --images` (config.yaml: dataset.generator
//    "imgiv simulate"), min_corner_eigenvalue 1e-3 and sub-pixel corners (half-window 4): their
//    flat sky and ground give only noise "corners" once the sprites are taken, and the sprites
//    are exact checker corners. On the real EuRoC excerpt the floor would cut features/frame
//    from 144 to 111, hence not a default.
TrackDatasetOptions datasetTrackOptions(const std::string& dataset_dir);

// True when the dataset has an image list (cam0/data.csv), i.e. trackDatasetImages can run.
bool datasetHasImages(const std::string& dataset_dir);

}  // namespace imgiv::vision
