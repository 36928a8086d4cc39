#pragma once
// The fault directions of `imgiv sweep`, per mode, as fault files of sim/fault_schedule.h
// (docs/dataset-format.md): GNSS, every pseudorange of one satellite of each constellation (the
// simulator chooses it: tracked throughout the window, highest minimum elevation); IMU, each
// accelerometer and gyroscope axis alone and all axes of both together (the paper's fault);
// vision, one feature (the track with the most observations in the window), half of the
// feature ids, every feature, on u and v ("all" names every direction of a mode); IMU "worst",
// the monitor's own worst step (imgiv sweep finds it per seed with a fault-free run, and
// worstImuFaultYaml injects it); GNSS "worst", the monitor's own worst satellite fault, its
// per-keyframe pseudorange and Doppler profile (worstGnssFaultYaml). Header only (the tools glob only *_command.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace imgiv::tools::sweep {

struct FaultWindowSpec {
  double start_s = 60.0, end_s = 80.0;
  std::string shape = "step";  // or "ramp": 0 at start to the magnitude at end
};

struct Direction {
  const char* mode;  // "gnss", "imu", "vision"
  const char* name;
  const char* what;
};

inline const std::vector<Direction>& directions() {
  static const std::vector<Direction> all = {
      {"gnss", "G", "one GPS satellite, every pseudorange"},
      {"gnss", "C", "one BeiDou satellite, every pseudorange"},
      {"gnss", "E", "one Galileo satellite, every pseudorange"},
      {"gnss", "R", "one GLONASS satellite, every pseudorange"},
      {"imu", "accel-x", "accelerometer x"},
      {"imu", "accel-y", "accelerometer y"},
      {"imu", "accel-z", "accelerometer z"},
      {"imu", "gyro-x", "gyroscope x (magnitude x gyro-per-accel)"},
      {"imu", "gyro-y", "gyroscope y (magnitude x gyro-per-accel)"},
      {"imu", "gyro-z", "gyroscope z (magnitude x gyro-per-accel)"},
      {"imu", "accel+gyro", "every accelerometer and gyroscope axis (gyroscope: magnitude x gyro-per-accel)"},
      {"imu", "worst",
       "the monitor's worst step over the test window at the fault start (fault-free run of the seed), scaled so "
       "that max(|accel|, |gyro| / gyro-per-accel) = magnitude"},
      {"gnss", "worst",
       "the monitor's worst satellite fault over the test window at the fault start (fault-free run of the seed): "
       "its satellite and per-keyframe pseudorange and Doppler profile, scaled so that the largest pseudorange offset "
       "= magnitude"},
      {"vision", "one", "one feature: the track with the most observations in the window, u and v"},
      {"vision", "half", "half of the feature ids, u and v"},
      {"vision", "every", "every feature, u and v"}};
  return all;
}

/// One keyframe of a worst satellite fault's profile: its time from the profile's first keyframe
/// [s] and the pseudorange [m] and Doppler [m/s, range rate] offsets there.
struct ProfileEntry {
  double t_s = 0.0, pseudorange_m = 0.0, doppler_mps = 0.0;
};

/// "all" → every direction of the mode; else a comma-separated list of its directions' names.
inline std::vector<Direction> parseDirections(const std::string& mode, const std::string& list) {
  std::vector<Direction> out;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    bool found = false;
    for (const Direction& d : directions()) {
      if (d.mode != mode || (list != "all" && name != d.name)) continue;
      out.push_back(d);
      found = true;
    }
    if (!found) throw std::invalid_argument("--direction: '" + name + "' is not a direction of mode " + mode);
  }
  if (out.empty()) throw std::invalid_argument("--direction: none given");
  return out;
}

/// The fault file of one direction at one magnitude (m, m/s² or px; gyroscope rad/s =
/// magnitude · gyro_per_accel).
inline std::string faultYaml(const Direction& d, double magnitude, double gyro_per_accel, const FaultWindowSpec& w) {
  std::ostringstream y;
  y.precision(17);
  y << "# imgiv sweep: mode " << d.mode << ", direction " << d.name << ", magnitude " << magnitude << "\nfaults:\n";
  std::ostringstream tail;
  tail.precision(17);
  tail << ", shape: " << w.shape << ", start: " << w.start_s << ", end: " << w.end_s << "}\n";
  const std::string name = d.name, mode = d.mode;
  if (mode == "gnss") {
    y << "  - {sensor: gnss, observable: pseudorange, select: {system: " << name << ", count: 1}, magnitude: " << magnitude
      << tail.str();
  } else if (mode == "imu") {
    const bool accel = name.rfind("accel", 0) == 0, gyro = name.find("gyro") != std::string::npos;
    const std::string axis = name.size() > 2 && name[name.size() - 2] == '-' ? std::string(1, name.back()) : "";
    const std::string axes = axis.empty() ? "[x, y, z]" : "[" + axis + "]";
    if (accel)
      y << "  - {sensor: imu, component: accelerometer, axes: " << axes << ", magnitude: " << magnitude << tail.str();
    if (gyro)
      y << "  - {sensor: imu, component: gyroscope, axes: " << axes << ", magnitude: " << magnitude * gyro_per_accel
        << tail.str();
  } else {
    const std::string features = name == "one" ? "{count: 1}" : name == "half" ? "{fraction: 0.5}" : "all";
    y << "  - {sensor: vision, features: " << features << ", magnitude: " << magnitude << tail.str();
  }
  return y.str();
}

/// A worst-case IMU step (accelerometer x, y, z, gyroscope x, y, z; any scale) scaled so that
/// max(‖accelerometer part‖, ‖gyroscope part‖ / gyro_per_accel) = 1: at magnitude m the
/// accelerometer step is at most m m/s² and the gyroscope step at most m · gyro_per_accel rad/s.
inline std::array<double, 6> unitImuStep(const std::array<double, 6>& v, double gyro_per_accel) {
  const double a = std::hypot(v[0], v[1], v[2]), g = std::hypot(v[3], v[4], v[5]);
  const double scale = std::max(a, g / gyro_per_accel);
  if (!(scale > 0.0)) throw std::invalid_argument("sweep: a worst IMU step of zero length");
  std::array<double, 6> out{};
  for (std::size_t i = 0; i < 6; ++i) out[i] = v[i] / scale;
  return out;
}

/// A worst satellite fault's profile scaled so that its largest |pseudorange offset| is 1 m: at
/// magnitude m the pseudorange offsets reach m metres, the Dopplers scaled alike.
inline std::vector<ProfileEntry> unitSatelliteProfile(std::vector<ProfileEntry> p) {
  double scale = 0.0;
  for (const ProfileEntry& e : p) scale = std::max(scale, std::abs(e.pseudorange_m));
  if (!(scale > 0.0)) throw std::invalid_argument("sweep: a worst satellite fault with no pseudorange offset");
  for (ProfileEntry& e : p) {
    e.pseudorange_m /= scale;
    e.doppler_mps /= scale;
  }
  return p;
}

/// The fault file of the worst satellite fault at one magnitude: the satellite's profile
/// (unitSatelliteProfile) times the magnitude, from the fault's start (sim: observable profile).
inline std::string worstGnssFaultYaml(const std::string& satellite, const std::vector<ProfileEntry>& unit,
                                      double magnitude, const FaultWindowSpec& w) {
  std::ostringstream y;
  y.precision(17);
  y << "# imgiv sweep: mode gnss, direction worst, magnitude " << magnitude << "\nfaults:\n";
  y << "  - {sensor: gnss, observable: profile, satellites: [" << satellite << "], profile: [";
  for (std::size_t i = 0; i < unit.size(); ++i)
    y << (i ? ", " : "") << "[" << unit[i].t_s << ", " << unit[i].pseudorange_m << ", " << unit[i].doppler_mps << "]";
  y << "], magnitude: " << magnitude << ", shape: " << w.shape << ", start: " << w.start_s << ", end: " << w.end_s << "}\n";
  return y.str();
}

/// The fault file of the worst IMU step at one magnitude: unit (unitImuStep) · magnitude.
inline std::string worstImuFaultYaml(const std::array<double, 6>& unit, double magnitude, const FaultWindowSpec& w) {
  std::ostringstream y;
  y.precision(17);
  y << "# imgiv sweep: mode imu, direction worst, magnitude " << magnitude << "\nfaults:\n";
  y << "  - {sensor: imu, component: vector, vector: [";
  for (std::size_t i = 0; i < 6; ++i) y << (i ? ", " : "") << unit[i];
  y << "], magnitude: " << magnitude << ", shape: " << w.shape << ", start: " << w.start_s << ", end: " << w.end_s << "}\n";
  return y.str();
}

}  // namespace imgiv::tools::sweep
