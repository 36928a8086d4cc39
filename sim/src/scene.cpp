#include "imgiv/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "imgiv/sim/random.h"

namespace imgiv::sim {
namespace {
constexpr double kPi = std::numbers::pi;

// Ray/box slab test: smallest t in (0, t_max) at which origin + t d is inside the box.
bool rayHitsBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SceneBox& b, double t_max) {
  double t0 = 1e-9, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.min_w[a] || o[a] > b.max_w[a]) return false;
      continue;
    }
    double ta = (b.min_w[a] - o[a]) / d[a], tb = (b.max_w[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

bool rayHitsCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SceneCylinder& c, double t_max) {
  // |o_xy + t d_xy - c|² = r², then the height of the hit must lie in [0, h].
  const Eigen::Vector2d f = o.head<2>() - c.centre_w;
  const Eigen::Vector2d dxy = d.head<2>();
  const double A = dxy.squaredNorm();
  if (A < 1e-18) return false;
  const double B = 2.0 * f.dot(dxy), C = f.squaredNorm() - c.radius_m * c.radius_m;
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  double t_in = (-B - sq) / (2 * A), t_out = (-B + sq) / (2 * A);
  t_in = std::max(t_in, 1e-9);
  t_out = std::min(t_out, t_max);
  if (t_in > t_out) return false;
  // z along the chord is monotonic: the chord is inside [0, h] somewhere iff the interval
  // [z(t_in), z(t_out)] overlaps it.
  const double z_a = o.z() + t_in * d.z(), z_b = o.z() + t_out * d.z();
  return std::min(z_a, z_b) <= c.height_m && std::max(z_a, z_b) >= 0.0;
}
}  // namespace

bool Scene::blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const {
  for (const auto& b : boxes_)
    if (rayHitsBox(o, d, b, t_max)) return true;
  for (const auto& c : trees_)
    if (rayHitsCylinder(o, d, c, t_max)) return true;
  return false;
}

bool Scene::segmentBlocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double end_margin_m) const {
  const Eigen::Vector3d ab = b - a;
  const double len = ab.norm();
  if (len <= end_margin_m) return false;
  return blocked(a, ab / len, len - end_margin_m);
}

bool Scene::rayBlocked(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  return blocked(origin, direction, std::numeric_limits<double>::infinity());
}

Scene Scene::sportsField(const SportsFieldGeometry& g, std::uint64_t seed) {
  Scene s;
  Rng rng = makeRng(seed, RngStream::kLandmarks);
  const double L = g.straight_length_m, R = g.radius_m;
  const double outer_y = R + 10.0;  // 8 lanes of 1.22 m and a margin
  auto addLandmark = [&s](const Eigen::Vector3d& p, const Eigen::Vector3d& n, double range, LandmarkKind k, int solid) {
    Landmark l;
    l.id = static_cast<int>(s.landmarks_.size());
    l.p_w = p;
    l.normal_w = n;
    l.max_range_m = range;
    l.kind = k;
    l.solid = solid;
    s.landmarks_.push_back(l);
  };

  // Grandstands: the main one north of the track, a smaller one south. Landmarks on their
  // faces towards the field (front, stepped as seat rows) and on their top edge.
  struct StandSpec { double x0, x1, y_front, depth, height; double facing; };
  const StandSpec stands[] = {{-60.0, 60.0, outer_y + 8.0, 16.0, 12.0, -1.0},
                              {-35.0, 35.0, -(outer_y + 8.0), 9.0, 6.0, 1.0}};
  for (const auto& st : stands) {
    const double y_in = st.y_front, y_out = st.y_front - st.facing * st.depth;
    SceneBox box{{st.x0, std::min(y_in, y_out), 0.0}, {st.x1, std::max(y_in, y_out), st.height}, "stand"};
    const int solid = static_cast<int>(s.boxes_.size());
    s.boxes_.push_back(box);
    const Eigen::Vector3d n(0.0, st.facing, 0.0);
    for (double x = st.x0 + 0.5; x < st.x1 - 0.5; x += 1.0) {
      for (double z = 0.5; z < st.height - 0.3; z += 0.9) {
        const Eigen::Vector3d p(x + rng.uniform(-0.6, 0.6), y_in + st.facing * 0.01, z + rng.uniform(-0.4, 0.4));
        addLandmark(p, n, 110.0, LandmarkKind::kStand, solid);
      }
    }
  }

  // Trees: rows beyond both bends and a few along the south side.
  for (int side = -1; side <= 1; side += 2) {
    for (int k = 0; k < 14; ++k) {
      const double y = -60.0 + k * 9.0 + rng.uniform(-2.0, 2.0);
      const double x = side * (L / 2 + R + 22.0 + rng.uniform(0.0, 8.0));
      s.trees_.push_back({{x, y}, rng.uniform(1.5, 2.8), rng.uniform(6.0, 11.0)});
    }
  }
  for (int k = 0; k < 8; ++k)
    s.trees_.push_back({{-100.0 + 28.0 * k + rng.uniform(-3, 3), -(outer_y + 30.0 + rng.uniform(0, 6))},
                        rng.uniform(1.5, 2.5), rng.uniform(5.0, 9.0)});
  for (std::size_t ti = 0; ti < s.trees_.size(); ++ti) {
    const auto& t = s.trees_[ti];
    for (int k = 0; k < 60; ++k) {
      const double a = rng.uniform(0.0, 2.0 * kPi);
      const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
      const Eigen::Vector3d p(t.centre_w.x() + (t.radius_m + 0.01) * n.x(),
                              t.centre_w.y() + (t.radius_m + 0.01) * n.y(), rng.uniform(0.5, t.height_m - 0.2));
      addLandmark(p, n, 90.0, LandmarkKind::kTree, -1);
    }
  }

  // Buildings on a ring 140-230 m from the centre, facades facing the field.
  for (int k = 0; k < 14; ++k) {
    const double az = 2.0 * kPi * (k + rng.uniform(0.1, 0.9)) / 14.0;
    const double dist = rng.uniform(140.0, 230.0);
    const double w = rng.uniform(25.0, 60.0), d = rng.uniform(12.0, 25.0), h = rng.uniform(12.0, 45.0);
    const Eigen::Vector2d c(dist * std::cos(az), dist * std::sin(az));
    // Axis-aligned box; its face towards the field is the one whose normal best points at the origin.
    const bool ew = std::abs(c.x()) > std::abs(c.y());  // field lies east/west of it
    const double hx = ew ? d / 2 : w / 2, hy = ew ? w / 2 : d / 2;
    SceneBox box{{c.x() - hx, c.y() - hy, 0.0}, {c.x() + hx, c.y() + hy, h}, "building"};
    const int solid = static_cast<int>(s.boxes_.size());
    s.boxes_.push_back(box);
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    if (ew) n.x() = c.x() > 0 ? -1.0 : 1.0; else n.y() = c.y() > 0 ? -1.0 : 1.0;
    const double face = ew ? (c.x() > 0 ? box.min_w.x() : box.max_w.x()) : (c.y() > 0 ? box.min_w.y() : box.max_w.y());
    const double along0 = ew ? box.min_w.y() : box.min_w.x();
    for (double a = 1.0; a < w - 1.0; a += 2.0) {
      for (double z = 1.5; z < h - 0.5; z += 2.2) {
        const double along = along0 + a + rng.uniform(-0.5, 0.5);
        const double zz = z + rng.uniform(-0.3, 0.3);
        const Eigen::Vector3d p = ew ? Eigen::Vector3d(face + 0.01 * n.x(), along, zz)
                                     : Eigen::Vector3d(along, face + 0.01 * n.y(), zz);
        addLandmark(p, n, 320.0, LandmarkKind::kBuilding, solid);
      }
    }
  }

  // Fence around the track (outer edge), posts and boards: visible from both sides.
  const SportsFieldGeometry fence{L, outer_y, 0.0};
  const double fence_len = fence.lapLength();
  for (double sd = 0.0; sd < fence_len; sd += 0.7) {
    const TrackPoint tp = fence.pointAt(sd);
    for (double z : {0.2, 0.7, 1.2, 1.7}) {
      const Eigen::Vector3d p(tp.xy.x() + rng.uniform(-0.05, 0.05), tp.xy.y() + rng.uniform(-0.05, 0.05),
                              z + rng.uniform(-0.15, 0.15));
      addLandmark(p, Eigen::Vector3d::Zero(), 60.0, LandmarkKind::kFence, -1);
    }
  }
  // Ground texture: on the track's eight lanes and a strip of grass inside and outside.
  for (double sd = 0.0; sd < g.lapLength(); sd += 1.0) {
    const TrackPoint tp = g.pointAt(sd);
    for (double off = -6.0; off <= 11.0; off += 1.4) {
      const double o = off + rng.uniform(-0.5, 0.5);
      const Eigen::Vector2d xy = tp.xy - o * tp.inward + Eigen::Vector2d(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4));
      addLandmark(Eigen::Vector3d(xy.x(), xy.y(), 0.0), Eigen::Vector3d::UnitZ(), 18.0, LandmarkKind::kGround, -1);
    }
  }
  return s;
}

}  // namespace imgiv::sim
