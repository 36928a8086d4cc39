#pragma once
// Fault injection: which measurements are corrupted, when, and how (paper section V).
// Times count from the scenario's start (seconds); a fault is active on start <= t < end.
// Shapes: step (the magnitude throughout the window) or ramp (0 at start growing linearly to the
// magnitude at end). The six modes of the paper are built in (faultsForMode); a YAML file can
// give any list (loadFaultFile, format in docs/dataset-format.md).
#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace imgiv::sim {

enum class FaultSensor { kImu, kGnss, kVision };
enum class FaultShape { kStep, kRamp };

struct GnssProfileEntry {
  double t_s = 0.0;  // from the fault's start
  double pseudorange_m = 0.0;
  double doppler_mps = 0.0;
};

struct FaultSpec {
  FaultSensor sensor = FaultSensor::kImu;
  double start_s = 0.0;
  double end_s = 0.0;
  FaultShape shape = FaultShape::kStep;
  double magnitude = 0.0;  // m/s² (accelerometer), rad/s (gyroscope), m (pseudorange),
                           // m/s (Doppler, as range rate), px (vision)

  // IMU: "accelerometer" or "gyroscope"; axes x, y, z.  Vision: axes u, v (first two).
  // IMU "vector": any step of both sensors, imu_vector · valueAt(t) added to each sample
  // (accelerometer x, y, z [m/s²], gyroscope x, y, z [rad/s], body frame); axes unused.
  std::string component = "accelerometer";
  std::array<bool, 3> axes{true, true, true};
  std::array<double, 6> imu_vector{};

  // GNSS: explicit satellites ("G05"), or an automatic choice of select_count satellites of
  // select_system (the ones with the highest minimum elevation over the window, among those
  // tracked throughout it); the choice is written to faults.yaml.
  std::vector<std::string> satellites;
  char select_system = 'G';
  int select_count = 0;
  std::string observable = "pseudorange";  // or "doppler", "profile", or "outage" (every satellite removed)
  // GNSS "profile": per-epoch pseudorange [m] and Doppler [m/s, as range rate] offsets of the
  // satellites named (e.g. a monitor's worst fault: IntegrityReport::gnss_worst), each entry at a
  // time from start [s]; an epoch takes the latest entry at or before it (none before the
  // first), times valueAt(t) (step: magnitude; ramp: 0 at start to magnitude at end).
  std::vector<GnssProfileEntry> profile;

  // Vision: all features (fraction 1), a random fraction of the feature ids, explicit ids, or
  // an automatic choice of feature_count ids (the tracks with the most observations inside the
  // window; the choice is written to faults.yaml as feature_ids).
  double feature_fraction = 1.0;
  std::vector<std::int64_t> feature_ids;
  int feature_count = 0;

  // Filled by the simulator: what was actually corrupted.
  std::int64_t affected_measurements = 0;

  /// The offset at t_s (0 outside the window).
  double valueAt(double t_s) const;
  bool activeAt(double t_s) const { return t_s >= start_s && t_s < end_s; }
  /// Vision: whether feature `id` is in the subset (deterministic per seed).
  bool appliesToFeature(std::int64_t id, std::uint64_t seed) const;
  /// "imu/accelerometer", "gnss/pseudorange", "vision".
  std::string label() const;
  /// IMU: the offset of an accelerometer (gyroscope = false) or gyroscope sample at t_s.
  std::array<double, 3> imuOffsetAt(double t_s, bool gyroscope) const;
  /// GNSS: the offset at t_s of the pseudorange (doppler = false) or the Doppler [m/s] of a
  /// faulty satellite: valueAt(t_s), times the profile's entry for a "profile".
  double gnssOffsetAt(double t_s, bool doppler) const;
};

struct FaultSchedule {
  std::string mode = "none";       // a mode name or the YAML file's path
  std::vector<FaultSpec> faults;
  std::vector<FaultSpec> dropped;  // removed because they start after the end of the run
  std::vector<std::string> warnings;

  bool empty() const { return faults.empty(); }
};

/// none, imu, gnss, gnss+imu, vision, vision+imu (paper section V); throws on another name.
FaultSchedule faultsForMode(const std::string& mode);
/// A mode name, or else the path of a YAML fault file.
FaultSchedule loadFaults(const std::string& mode_or_file);
/// Reads a YAML fault file (throws std::runtime_error naming the file, entry and field).
/// A GNSS profile's `profile_file` (a path relative to the YAML file's folder) is read by
/// loadGnssProfile.
FaultSchedule loadFaultFile(const std::string& path);

/// A GNSS profile file: CSV with the header t_s,pseudorange_m,doppler_mps and one entry a line,
/// times increasing (throws std::runtime_error naming the file, line and field).
std::vector<GnssProfileEntry> loadGnssProfile(const std::string& path);

/// Drops faults that start at or after duration_s and clips those that end after it, with a
/// warning each (kept in schedule->warnings and printed to *warn when given).
void clipFaultsToDuration(FaultSchedule* schedule, double duration_s, std::ostream* warn);

std::string toString(FaultSensor sensor);
std::string toString(FaultShape shape);

}  // namespace imgiv::sim
