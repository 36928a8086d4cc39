#pragma once
// The vision part of the window: camera frames buffered until their keyframe, feature tracks,
// and the inverse-depth landmarks with their factors.
//
// The camera frame nearest to a keyframe's time (within max_frame_offset_s; moved to the
// keyframe's time by the features' image velocities when it is more than frame_tolerance_s away:
// camera_frame_buffer.h) gives the keyframe's feature observations; frames between keyframes
// are not used (as the GNSS epochs between them). A
// feature is anchored in the first keyframe that sees it: its landmark (x, y, λ) is the anchor
// bearing on the unit plane and the inverse depth in that camera (eqs. 3-4), observed by the
// anchor's own InverseDepthAnchorFactor and by one InverseDepthFactor at each later keyframe,
// each with one observation's pixel noise. It enters the window once two-view triangulation
// against a later keyframe has enough parallax (the observations before that are kept and
// added then).
//
// When the anchor keyframe leaves the window (dropAnchoredIn), its landmarks go one of three
// ways (CameraOptions::landmark_exit):
// * marginalized (the default): into the prior with the keyframe, as VINS-Mono does. The prior
//   then spans the poses that observed them, its linearization held at their first estimates
//   (LinearPriorFactor), and the tracks start again at the next keyframe that sees them. The
//   prior keeps vision's share of the gyro bias about the vertical, which in a GNSS outage holds
//   the window's heading (the prior alone holds it there: the window's IMU and vision factors
//   are blind to a rotation about the vertical).
// * re-anchored in the next observing keyframe j: the point at the present estimate, seen from
//   camera j, becomes (x, y, λ) of a new variable (a new key: the smoother's values are not
//   overwritten), with j's observation as the anchor factor and the later observations' factors
//   anchored in j; the old variable leaves with its factors in the same update, and the
//   observation in the leaving keyframe is dropped. The point and every remaining residual are
//   unchanged at the present estimate. A track left with only its new anchor's observation
//   leaves the window and waits for a later keyframe to triangulate it again, and so does one
//   whose remaining observations are all within min_parallax_rad of the new anchor's ray (its
//   inverse depth would be almost unobserved: LM walked along it without converging and drove
//   it past drop_depth_m); a track with none is forgotten. A feature lives as long as it is
//   tracked, but the vision information of the leaving keyframe is lost, and in an outage each
//   solve re-estimates the bias from the window's few seconds of vision and turns the whole
//   window with it (degrees in one solve).
// * dropped with their factors: the tracks are forgotten and a landmark's key is its feature id.
// Landmarks are variables without a timestamp of the smoother: they leave the window with
// their last factor.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/key.h"
#include "imgiv/core/pose3.h"
#include "imgiv/estimator/camera_frame_buffer.h"
#include "imgiv/estimator/window_update.h"

namespace imgiv::estimator {

/// What becomes of the landmarks anchored in a keyframe that leaves the window.
enum class LandmarkExit {
  kMarginalize,  // into the prior with the keyframe; their tracks start again
  kReanchor,     // re-anchored in their next observing keyframe; the leaving observation is lost
  kDrop,         // dropped with their factors; their tracks forgotten
};

struct CameraOptions {
  bool enabled = false;
  /// Camera → IMU: p_imu = R p_c + t.
  Pose3 T_imu_cam;
  /// Focal lengths [px] and pixel noise σ_px of each coordinate of a feature. An observation's
  /// noise on the unit plane is σ_px² (J_πᵀ J_π)⁻¹ with J_π its FeatureObservation::pixel_jacobian
  /// (diag(f_x, f_y) when not given).
  double fx = 1.0, fy = 1.0, sigma_px = 1.0;
  /// Triangulation: the anchor and the current rays must differ by this angle, and the depth
  /// lie within [min_depth_m, max_depth_m]. A landmark whose estimated depth later falls below
  /// min_depth_m is dropped (dropInvalid): without parallax the solve walks along its inverse
  /// depth into the camera (to 0.2 mm on the still GEONET replay), where its factors give two
  /// keyframes' relative position 10¹¹ times the information the pseudoranges give the absolute
  /// one, below the factorization's pivot tolerance.
  double min_parallax_rad = 0.02;
  double min_depth_m = 0.5, max_depth_m = 300.0;
  /// A landmark whose estimated depth passes this is dropped (dropInvalidLandmarks): its inverse
  /// depth is then within a small step of 0, where its factors cannot be evaluated, and a
  /// solve whose gradient pushes it there can only take vanishing steps (10 × max_depth_m).
  double drop_depth_m = 3000.0;
  /// What becomes of the landmarks anchored in the keyframe that leaves the window (the file
  /// comment; docs/vision.md has the figures of the three).
  LandmarkExit landmark_exit = LandmarkExit::kMarginalize;
  /// A frame is the keyframe's frame as it is when their times differ by less than this.
  double frame_tolerance_s = 0.002;
  /// A keyframe takes the nearest frame within this of its time, its features moved to the
  /// keyframe's time (camera_frame_buffer.h). 30 ms: more than half the interval of a 20 Hz
  /// camera (25 ms), so one frame is always in reach at any offset, and less than a 30 Hz
  /// camera's interval (33 ms); a frame further away needs a velocity over a longer time.
  double max_frame_offset_s = 0.03;
  /// A feature's image velocity is taken against the frame before only if that frame is at
  /// most this much older (a frame gap makes the difference a poor velocity).
  double max_velocity_interval_s = 0.15;
  /// The image's angular acceleration the compensation's second-order error is given for
  /// (camera_frame_buffer.h): 3 rad/s², a hand-held rig's sway at walking pace (on the simulated
  /// sports field the noise-free compensation errors at 17 and 25 ms imply a median of 2.4 and a
  /// 95th percentile of 3.7 rad/s²: 0.31 and 0.48 px at 17 ms); 0: the error left out.
  double image_acceleration_rad_s2 = 3.0;
};

/// What the keyframes did with the camera frames: frames received, taken by a keyframe (as
/// they are or time-compensated), keyframes with no frame within max_frame_offset_s, and the
/// observations taken and left out for want of a velocity.
struct CameraFrameStats {
  int frames = 0;
  int taken = 0, taken_compensated = 0;
  int keyframes_without_frame = 0;
  int observations = 0, observations_without_velocity = 0;
};

class VisionLandmarks {
 public:
  explicit VisionLandmarks(CameraOptions options)
      : opt_(std::move(options)),
        frames_(opt_.max_frame_offset_s, opt_.frame_tolerance_s, opt_.max_velocity_interval_s, opt_.sigma_px,
                opt_.image_acceleration_rad_s2 * opt_.fx) {}

  /// Buffers a frame; frames before t_keep are forgotten (they can no longer be a keyframe's).
  void addFrame(double t, const std::vector<FeatureObservation>& features, double t_keep);
  /// The frame a keyframe at t takes, its features moved to t (CameraFrameBuffer::frameAt).
  std::optional<KeyframeFrame> frameAt(double t) const { return frames_.frameAt(t); }
  /// VINS-Mono's parallax rule at a candidate keyframe time t: the mean pixel displacement of
  /// the features shared with the last keyframe's frame reaches parallax_px, or fewer than
  /// min_tracked are shared. False when there is no frame at t or no last keyframe frame.
  bool parallaxReached(double t, double parallax_px, int min_tracked) const;

  /// The observations of keyframe k's frame (at time t) into the update: new tracks, factors of
  /// the landmarks in the window, and landmarks that triangulate now (with their earlier
  /// observations). Keyframe k's pose is the update's.
  void addKeyframe(std::uint64_t k, double t, WindowUpdate& update);
  /// In the update that marginalizes keyframe k (after addKeyframe of the new keyframe): the
  /// tracks anchored in k are re-anchored in their next observing keyframe (the landmarks of the
  /// window under a new key, their factors of the window and of the update replaced); a track
  /// with no later observation is forgotten.
  void dropAnchoredIn(std::uint64_t k, WindowUpdate& update);
  /// Removes (in the update) the landmarks of the window any of whose factors (excluded ones
  /// too) cannot be evaluated at the window's values, or whose depth is beyond
  /// CameraOptions::drop_depth_m or below min_depth_m, with those factors; returns how many. Such a factor is left
  /// out of the linear system but makes every LM trial's cost infinite, so the solve could
  /// never accept a step (VINS-Mono drops its landmarks of negative depth after each solve for
  /// the same reason).
  int dropInvalid(WindowUpdate& update);

  /// Landmarks in the window, and those dropped so far by dropInvalid.
  /// Forgets the tracks and landmarks (the window is started again); the buffered frames and
  /// the counts stay.
  void forgetWindow();
  int inWindow() const { return in_window_; }
  int dropped() const { return dropped_; }
  /// Landmarks re-anchored so far (dropAnchoredIn).
  int reanchored() const { return reanchored_; }
  /// The frames and what the keyframes took of them.
  CameraFrameStats frameStats() const;

 private:
  struct Track {
    std::uint64_t anchor;             // keyframe index
    Eigen::Vector2d anchor_uv;        // unit plane
    Eigen::Matrix2d anchor_jacobian;  // FeatureObservation::pixel_jacobian of the anchor
    double anchor_sigma_px;           // FeatureObservation::sigma_px of the anchor
    Key key = 0;                      // the landmark's variable while in_window
    bool in_window = false;
    bool dropped = false;             // removed by dropInvalid: not observed again
    /// The observations at keyframes after the anchor, oldest first: waiting for triangulation
    /// (not in_window), or each with its InverseDepthFactor (in_window).
    std::vector<std::pair<std::uint64_t, FeatureObservation>> later;
  };
  /// cos of the angle between the rays of uv_a in camera a and uv_k in camera k (rotations only).
  double parallaxCos(const WindowUpdate& values, std::uint64_t a, const Eigen::Vector2d& uv_a, std::uint64_t k,
                     const Eigen::Vector2d& uv_k) const;
  /// Whether a later observation's ray is min_parallax_rad or more from the anchor's.
  bool hasParallax(const WindowUpdate& values, const Track& track) const;
  std::optional<double> triangulateInverseDepth(const WindowUpdate& update, std::uint64_t anchor,
                                                const Eigen::Vector2d& uv_a, std::uint64_t k,
                                                const Eigen::Vector2d& uv_k) const;
  void addObservation(std::int64_t id, const Track& track, std::uint64_t k, const FeatureObservation& obs,
                      WindowUpdate& update) const;
  /// Inserts the landmark under a new key with its anchor factor and a factor per later observation.
  void insertLandmark(std::int64_t id, Track& track, const Eigen::Vector3d& value, WindowUpdate& update);
  /// Moves the track's anchor to its oldest later observation; returns false (the track is to
  /// be forgotten) when it has none. A landmark of the window is re-inserted there (see the file
  /// comment), or leaves the window when it has no observation left after the new anchor's; the
  /// old key, whose factors are to be removed, is appended to leaving.
  bool reanchor(std::int64_t id, Track& track, WindowUpdate& update, std::vector<Key>& leaving);

  CameraOptions opt_;
  CameraFrameBuffer frames_;
  CameraFrameStats stats_;
  std::unordered_map<std::int64_t, Eigen::Vector2d> last_keyframe_features_;  // of the newest keyframe's frame
  std::map<std::int64_t, Track> tracks_;
  std::unordered_map<Key, std::int64_t> feature_of_;  // landmark key → feature id, in the window
  std::uint64_t next_landmark_ = 0;                    // the index of the next landmark key
  int in_window_ = 0;
  int dropped_ = 0;
  int reanchored_ = 0;
};

}  // namespace imgiv::estimator
