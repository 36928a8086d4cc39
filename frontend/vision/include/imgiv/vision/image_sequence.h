#pragma once
// Running the tracker over a dataset's image sequence: the EuRoC layout cam0/data.csv +
// cam0/data/*.png, with the camera from DATASET/config.yaml (cam0) or DATASET/cam0/sensor.yaml.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/gyro_integration.h"
#include "imgiv/vision/image_list.h"

namespace imgiv::vision {

// DATASET/config.yaml when it has a cam0 section, else DATASET/cam0/sensor.yaml.
std::unique_ptr<CameraModel> loadDatasetCamera(const std::string& dataset_dir);

struct SequenceSummary {
  int frames = 0;
  int skipped = 0;
  long observations = 0;
  std::vector<double> frame_time_ms;  // wall time per tracked frame
  std::vector<double> frame_cpu_ms;   // CPU time of the tracking thread per tracked frame
  std::vector<std::string> skip_messages;  // "t_ns: reason"
};

// Reads each image (cv::imread; unreadable -> a reported skip) and tracks it. When gyro is
// given (and not empty), the IMU rotation between tracked frames seeds the flow, with
// gyro_bias subtracted. on_frame sees every result, skipped ones included.
SequenceSummary trackImageSequence(const std::vector<ImageEntry>& images, FeatureTracker& tracker,
                                   const std::function<void(const FrameResult&)>& on_frame,
                                   const std::vector<GyroSample>* gyro = nullptr,
                                   const Eigen::Vector3d& gyro_bias = Eigen::Vector3d::Zero());

// The whole front end for a dataset folder, as `imgiv run` needs it when there is no
// cam0/features.csv: camera from loadDatasetCamera, images from cam0/data.csv, every tracked
// feature of every good frame as a row of features.csv (t_ns as in data.csv). Skips are
// listed in *summary when given.
std::vector<FeatureObservation> trackDataset(const std::string& dataset_dir,
                                             const TrackerOptions& options = {},
                                             SequenceSummary* summary = nullptr);

}  // namespace imgiv::vision
