#include "imgiv/estimator/vision_landmarks.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Cholesky>

#include "imgiv/core/rot3.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/factors/inverse_depth_factor.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;

namespace {

// Every factor of a landmark carries one observation's pixel noise, mapped to the unit plane
// through the camera's projection at that observation (inverse_depth_factor.h); the anchor
// bearing is a state observed by its own factor, so no noise is shared between factors.
factors::InverseDepthFactor::Options factorOptions(const CameraOptions& cam, const Eigen::Matrix2d& pixel_jacobian) {
  factors::InverseDepthFactor::Options fo;
  fo.fx = cam.fx;
  fo.fy = cam.fy;
  fo.sigma_px = cam.sigma_px;
  fo.anchor_bearing_state = true;
  if (!pixel_jacobian.isZero()) fo.pixel_jacobian = pixel_jacobian;
  return fo;
}

Key landmarkKey(std::int64_t id) { return L(static_cast<std::uint64_t>(id)); }

}  // namespace

void VisionLandmarks::addFrame(double t, const std::vector<FeatureObservation>& features, double t_keep) {
  frames_.emplace_back(t, features);
  while (frames_.size() > 1 && frames_.front().first < t_keep) frames_.pop_front();
}

const std::vector<FeatureObservation>* VisionLandmarks::frameAt(double t) const {
  const std::vector<FeatureObservation>* frame = nullptr;
  for (const auto& [tf, obs] : frames_)
    if (std::fabs(tf - t) < opt_.frame_tolerance_s) frame = &obs;
  return frame;
}

bool VisionLandmarks::parallaxReached(double t, double parallax_px, int min_tracked) const {
  if (last_keyframe_features_.empty()) return false;
  const std::vector<FeatureObservation>* frame = frameAt(t);
  if (!frame) return false;
  // Mean pixel displacement of the shared features (VINS-Mono's parallax, no rotation compensation).
  double sum_px = 0.0;
  int shared = 0;
  for (const FeatureObservation& f : *frame) {
    auto it = last_keyframe_features_.find(f.id);
    if (it == last_keyframe_features_.end() || !f.point.allFinite()) continue;
    const Eigen::Vector2d d = f.point - it->second;
    sum_px += std::hypot(d.x() * opt_.fx, d.y() * opt_.fy);
    ++shared;
  }
  if (shared < min_tracked) return true;
  return sum_px / shared >= parallax_px;
}

std::optional<double> VisionLandmarks::triangulateInverseDepth(const WindowUpdate& values, std::uint64_t a,
                                                               const Eigen::Vector2d& uv_a, std::uint64_t k,
                                                               const Eigen::Vector2d& uv_k) const {
  const Rot3 Ra = values.at<Rot3>(Q(a)), Rk = values.at<Rot3>(Q(k));
  const Eigen::Matrix3d Rca = Ra.matrix() * opt_.T_imu_cam.rotation().matrix();
  const Eigen::Matrix3d Rck = Rk.matrix() * opt_.T_imu_cam.rotation().matrix();
  const Eigen::Vector3d pa = values.at<Eigen::Vector3d>(P(a)) + Ra.matrix() * opt_.T_imu_cam.translation();
  const Eigen::Vector3d pk = values.at<Eigen::Vector3d>(P(k)) + Rk.matrix() * opt_.T_imu_cam.translation();
  const Eigen::Vector3d da = Rca * uv_a.homogeneous(), dk = Rck * uv_k.homogeneous();
  const double cos_parallax = da.normalized().dot(dk.normalized());
  if (cos_parallax > std::cos(opt_.min_parallax_rad)) return std::nullopt;
  // Closest points of the two rays: pa + s da ≈ pk + u dk (least squares in s, u); s is the
  // depth in the anchor camera because da's camera-frame z component is 1.
  Eigen::Matrix<double, 3, 2> M;
  M << da, -dk;
  const Eigen::Vector2d su = (M.transpose() * M).ldlt().solve(M.transpose() * (pk - pa));
  if (!(su(0) >= opt_.min_depth_m && su(0) <= opt_.max_depth_m && su(1) > 0.0)) return std::nullopt;
  return 1.0 / su(0);
}

void VisionLandmarks::addObservation(std::int64_t id, const Track& track, std::uint64_t k,
                                     const FeatureObservation& obs, WindowUpdate& update) const {
  update.add(std::make_shared<factors::InverseDepthFactor>(P(track.anchor), Q(track.anchor), P(k), Q(k),
                                                           landmarkKey(id), track.anchor_uv, obs.point,
                                                           opt_.T_imu_cam, factorOptions(opt_, obs.pixel_jacobian), id),
             k);
}

void VisionLandmarks::insertLandmark(std::int64_t id, const Track& track, double inverse_depth,
                                     WindowUpdate& update) const {
  update.insert(landmarkKey(id), Eigen::Vector3d(track.anchor_uv.x(), track.anchor_uv.y(), inverse_depth));
  update.add(std::make_shared<factors::InverseDepthAnchorFactor>(landmarkKey(id), track.anchor_uv,
                                                                 factorOptions(opt_, track.anchor_jacobian), id),
             track.anchor);
}

void VisionLandmarks::addKeyframe(std::uint64_t k, double t, WindowUpdate& update) {
  const std::vector<FeatureObservation>* frame = frameAt(t);
  last_keyframe_features_.clear();
  if (!frame) return;
  for (const FeatureObservation& f : *frame)
    if (f.point.allFinite()) last_keyframe_features_[f.id] = f.point;
  for (const FeatureObservation& f : *frame) {
    if (!f.point.allFinite()) continue;
    auto it = tracks_.find(f.id);
    if (it == tracks_.end()) {
      tracks_.emplace(f.id, Track{k, f.point, f.pixel_jacobian, false, false, {}});
      continue;
    }
    Track& tr = it->second;
    if (tr.dropped) continue;
    if (tr.in_window) {
      addObservation(f.id, tr, k, f, update);
      continue;
    }
    tr.pending.emplace_back(k, f);
    const std::optional<double> rho = triangulateInverseDepth(update, tr.anchor, tr.anchor_uv, k, f.point);
    if (!rho) continue;
    insertLandmark(f.id, tr, *rho, update);
    tr.in_window = true;
    ++in_window_;
    for (const auto& [j, obs] : tr.pending) addObservation(f.id, tr, j, obs, update);
    tr.pending.clear();
  }
}

void VisionLandmarks::dropAnchoredIn(std::uint64_t k, WindowUpdate& update) {
  // The landmarks anchored in k are dropped with their factors (VINS-Mono's non-keyframe
  // scheme, not its keyframe one): marginalizing them into the prior made the prior
  // inconsistent with the later relinearized vision factors (χ² of the prior rows 1.0 per row
  // instead of 0.2), the first-estimate problem of VINS. The tracks anchored in k that never
  // reached the window are forgotten too.
  std::vector<Key> dropped_landmarks;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->second.anchor != k) { ++it; continue; }
    if (it->second.in_window) {
      dropped_landmarks.push_back(landmarkKey(it->first));
      --in_window_;
    }
    it = tracks_.erase(it);
  }
  if (dropped_landmarks.empty()) return;
  // Their factors in one pass over the graph (a pass per landmark was 5 % of a keyframe).
  update.removeTouching(dropped_landmarks);
}

int VisionLandmarks::dropInvalid(WindowUpdate& update) {
  const FactorGraph& graph = update.window().graph();
  const Values& values = update.window().values();
  // One pass over the graph: the landmarks of the factors on a landmark that cannot be evaluated
  // (factorsTouching per landmark walked the whole graph once for each of them, every keyframe).
  constexpr char kLandmark = symbolChr(L(0));
  std::set<std::int64_t> invalid;
  // Past drop_depth_m: the inverse depth is ~0 and LM steps towards λ ≤ 0 are all rejected (a
  // 5 px bias on every feature pushed landmarks to 1e-6..3e-4 m⁻¹ and stalled the window for 10 s).
  const double min_inverse_depth = 1.0 / opt_.drop_depth_m;
  for (const auto& [id, track] : tracks_) {
    if (!track.in_window) continue;
    const Key l = landmarkKey(id);
    if (values.exists(l) && !(values.at<Eigen::Vector3d>(l)(2) >= min_inverse_depth)) invalid.insert(id);
  }
  for (const auto& f : graph.slots()) {
    if (!f) continue;
    const bool on_landmark =
        std::any_of(f->keys().begin(), f->keys().end(), [&](Key key) { return symbolChr(key) == kLandmark; });
    if (!on_landmark || std::isfinite(f->error(values))) continue;
    for (Key key : f->keys())
      if (symbolChr(key) == kLandmark) invalid.insert(static_cast<std::int64_t>(symbolIndex(key)));
  }
  int dropped = 0;
  for (std::int64_t id : invalid) {
    const auto it = tracks_.find(id);
    if (it == tracks_.end() || !it->second.in_window) continue;
    Track& track = it->second;
    const Key l = landmarkKey(id);
    // Its value leaves the window with its last factor.
    for (FactorHandle h : factorsTouching(graph, {l})) update.remove(h);
    // The track stays, out of the window: its later observations are not re-triangulated
    // against an anchor whose bearing already failed.
    track.in_window = false;
    track.pending.clear();
    track.dropped = true;
    --in_window_;
    ++dropped;
  }
  dropped_ += dropped;
  return dropped;
}

}  // namespace imgiv::estimator
