#pragma once
// FeatureTracker: the KLT front end, after VINS-Fusion's feature_tracker.
//
// Per frame: pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK) from the previous frame, a
// forward-backward check (track back, keep points that return within fb_threshold_px), removal
// of points that left the image, RANSAC on the fundamental matrix between the previous and the
// current undistorted points (scaled to a virtual pinhole of ransac_focal_px so that the
// threshold is in pixels, as VINS does), then Shi-Tomasi corners (cv::goodFeaturesToTrack) in
// a mask that keeps min_distance_px from every surviving track, up to max_features. Longer
// tracks win when two are closer than min_distance_px. Each feature keeps its id for its life.
//
// Optional gyro-aided prediction: given the rotation of the IMU between the previous and the
// current frame, each point's bearing is rotated (infinite-depth assumption) and re-projected
// to seed the flow, R_cprev_ccur = R_imu_camᵀ R_iprev_icur R_imu_cam.
//
// Bad input (empty image, unreadable file, wrong resolution, unsupported pixel type, a frame
// without texture, a non-increasing timestamp) gives a FrameResult with skipped = true and a
// reason; the tracker's state is untouched and the next good frame tracks from the last good
// one.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "imgiv/vision/camera_model.h"
#include "imgiv/vision/shi_tomasi_detector.h"

namespace imgiv::vision {

struct TrackerOptions {
  int max_features = 150;
  double min_distance_px = 30.0;      // Shi-Tomasi minimum distance / mask radius
  double quality_level = 0.01;        // Shi-Tomasi, relative to the best corner
  int corner_block_size = 3;
  // Absolute floor on a new corner's strength (smaller structure-tensor eigenvalue, units of
  // cv::cornerMinEigenVal: Sobel/(4·block·255)). The relative quality_level is taken from the
  // strongest corner left in the mask; once every textured place is tracked, that is sensor
  // noise, and its "corners" would be tracked (LK and the forward-backward check follow noise
  // that barely moves). 0: off, as VINS.
  double min_corner_eigenvalue = 0.0;
  // Refine new corners to sub-pixel accuracy with cv::cornerSubPix over this half-window
  // (0: off, integer pixels as VINS). Exact on checker-like targets, but on natural texture it
  // shortens tracks (EuRoC excerpt: median length 94 -> 83 frames), hence off by default.
  int subpixel_half_window = 0;
  int lk_window_px = 21;
  int lk_pyramid_levels = 3;          // levels above the full resolution
  int lk_max_iterations = 30;
  double lk_epsilon = 0.01;
  bool forward_backward_check = true;
  double fb_threshold_px = 0.5;
  bool ransac = true;
  double ransac_threshold_px = 1.0;   // on the virtual pinhole below
  double ransac_confidence = 0.99;
  double ransac_focal_px = 460.0;
  int border_px = 1;                  // points closer to the edge are dropped
  bool equalize = false;              // CLAHE before tracking (dark or low-contrast imagery)
  double min_intensity_stddev = 1.0;  // below: a featureless frame, skipped
  // Detect new corners only when this many or more slots are free (1 = every frame that is
  // short of max_features, as VINS does). The Shi-Tomasi pass over the whole image is the
  // largest cost of a frame; waiting for 10 free slots keeps it off most frames.
  int min_new_features = 10;
};

struct TrackedFeature {
  std::uint64_t id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // distorted pixel
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // undistorted, on the plane z = 1
  bool xy_valid = false;
  int track_length = 1;                          // frames observed, this one included
};

struct FrameStats {
  int tracked = 0;            // survived from the previous frame
  int lost_lk = 0;            // LK status false or outside the image
  int rejected_fb = 0;        // forward-backward check
  int rejected_ransac = 0;    // fundamental-matrix RANSAC
  int detected = 0;           // new corners
  double time_ms = 0.0;       // wall time of track()
  double cpu_ms = 0.0;        // CPU time of the calling thread in track()
  double lk_ms = 0.0;         // pyramid + forward and backward LK (wall)
  double ransac_ms = 0.0;     // undistortion + fundamental-matrix RANSAC (wall)
  double detect_ms = 0.0;     // mask + Shi-Tomasi (wall)
};

struct FrameResult {
  std::int64_t t_ns = 0;
  bool skipped = false;
  std::string skip_reason;
  std::vector<TrackedFeature> features;
  FrameStats stats;
};

class FeatureTracker {
 public:
  explicit FeatureTracker(std::shared_ptr<const CameraModel> camera, TrackerOptions options = {});

  // Tracks into a new frame. image: 8-bit gray or BGR, the camera's size.
  // R_iprev_icur: the IMU rotation from the previous tracked frame to this one (gyro-aided).
  FrameResult track(std::int64_t t_ns, const cv::Mat& image,
                    const std::optional<Eigen::Matrix3d>& R_iprev_icur = std::nullopt);
  // A frame whose image could not be loaded: reports the skip, keeps the state.
  FrameResult skip(std::int64_t t_ns, std::string reason);

  const std::vector<TrackedFeature>& features() const { return features_; }
  const CameraModel& camera() const { return *camera_; }
  const TrackerOptions& options() const { return options_; }
  std::uint64_t nextId() const { return next_id_; }
  void reset();

 private:
  std::optional<std::string> checkImage(std::int64_t t_ns, const cv::Mat& image) const;
  void liftFeature(TrackedFeature* f) const;
  void detectNewFeatures(const cv::Mat& gray, FrameStats* stats);
  bool has_prev_ = false;

  std::shared_ptr<const CameraModel> camera_;
  TrackerOptions options_;
  // Buffers kept from frame to frame so that a frame allocates no image memory.
  std::vector<cv::Mat> prev_pyramid_, pyramid_;
  cv::Mat gray_, equalized_, mask_;
  ShiTomasiDetector detector_;
  std::vector<TrackedFeature> features_;
  std::uint64_t next_id_ = 0;
  std::optional<std::int64_t> last_t_ns_;
};

}  // namespace imgiv::vision
