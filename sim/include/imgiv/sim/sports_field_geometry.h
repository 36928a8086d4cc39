#pragma once
// SportsFieldGeometry: the 400 m running track of the "sports field" scenario in the w (ENU)
// frame: two straights parallel to x (east) joined by two semicircles, centred at the origin.
// Walking direction is counter-clockwise seen from above, as athletes run.
#include <Eigen/Core>

namespace imgiv::sim {

struct TrackPoint {
  Eigen::Vector2d xy;      // on the track's centre line [m]
  double heading_rad;      // of the tangent, from +x counter-clockwise (continuous over laps)
  Eigen::Vector2d inward;  // unit normal towards the field's centre (left of the walker)
};

struct SportsFieldGeometry {
  double straight_length_m = 84.39;  // IAAF standard straight
  double radius_m = 36.80;           // lane 1 walking line: 2·84.39 + 2π·36.80 ≈ 400.0 m
  double start_offset_m = 20.0;      // start point: this far along the south straight

  double lapLength() const;
  /// The point at arc length s from the start (any s >= 0, continuing over laps).
  TrackPoint pointAt(double s_m) const;
};

}  // namespace imgiv::sim
