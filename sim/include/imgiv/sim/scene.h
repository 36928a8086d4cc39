#pragma once
// Scene: what stands around the sports field, in the w (ENU) frame, as simple solids that
// both the camera (landmarks on their surfaces, occlusion) and the GNSS antenna (blocked lines
// of sight) see: boxes for the grandstands and buildings, vertical cylinders for the trees,
// a fence (points only, no occlusion) around the track, and texture on the ground (lane
// markings, worn track, grass) that is trackable only from close by.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "imgiv/sim/sports_field_geometry.h"

namespace imgiv::sim {

struct SceneBox {      // axis-aligned box
  Eigen::Vector3d min_w, max_w;
  const char* kind;    // "stand" or "building"
};

struct SceneCylinder {  // a tree: vertical cylinder (trunk and crown as one)
  Eigen::Vector2d centre_w;
  double radius_m;
  double height_m;
};

enum class LandmarkKind : std::uint8_t { kFence = 0, kStand = 1, kTree = 2, kBuilding = 3, kGround = 4 };

struct Landmark {
  int id = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  /// Outward surface normal; zero for points visible from every side (fence).
  Eigen::Vector3d normal_w = Eigen::Vector3d::Zero();
  double max_range_m = 50.0;  // beyond this the corner is too small to be tracked
  LandmarkKind kind = LandmarkKind::kFence;
  int solid = -1;             // index of the box/cylinder it lies on (-1: none)
};

class Scene {
 public:
  /// The sports field's surroundings (deterministic per seed).
  static Scene sportsField(const SportsFieldGeometry& geometry, std::uint64_t seed);

  const std::vector<SceneBox>& boxes() const { return boxes_; }
  const std::vector<SceneCylinder>& trees() const { return trees_; }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }

  /// True when the segment a -> b is blocked by a solid, ignoring the last `end_margin_m`
  /// metres (so that a point on a surface does not occlude itself).
  bool segmentBlocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double end_margin_m = 0.05) const;
  /// True when the ray from `origin` along unit `direction` hits a solid (GNSS line of sight).
  bool rayBlocked(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

 private:
  bool blocked(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_max) const;

  std::vector<SceneBox> boxes_;
  std::vector<SceneCylinder> trees_;
  std::vector<Landmark> landmarks_;
};

}  // namespace imgiv::sim
