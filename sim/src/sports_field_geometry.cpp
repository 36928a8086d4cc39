#include "imgiv/sim/sports_field_geometry.h"

#include <cmath>
#include <numbers>

namespace imgiv::sim {

double SportsFieldGeometry::lapLength() const {
  return 2.0 * straight_length_m + 2.0 * std::numbers::pi * radius_m;
}

TrackPoint SportsFieldGeometry::pointAt(double s_m) const {
  const double L = straight_length_m, R = radius_m, pi = std::numbers::pi;
  const double lap = lapLength();
  const double total = s_m + start_offset_m;
  const double laps = std::floor(total / lap);
  double s = total - laps * lap;
  const double heading_laps = 2.0 * pi * laps;
  TrackPoint p;
  // South straight from (-L/2, -R) eastwards, east bend, north straight westwards, west bend.
  if (s < L) {
    p.xy = {-L / 2 + s, -R};
    p.heading_rad = 0.0;
  } else if ((s -= L) < pi * R) {
    const double a = s / R;  // angle swept on the east bend
    p.xy = {L / 2 + R * std::sin(a), -R * std::cos(a)};
    p.heading_rad = a;
  } else if ((s -= pi * R) < L) {
    p.xy = {L / 2 - s, R};
    p.heading_rad = pi;
  } else {
    s -= L;
    const double a = s / R;
    p.xy = {-L / 2 - R * std::sin(a), R * std::cos(a)};
    p.heading_rad = pi + a;
  }
  p.heading_rad += heading_laps;
  p.inward = {-std::sin(p.heading_rad), std::cos(p.heading_rad)};
  return p;
}

}  // namespace imgiv::sim
