#include "imgiv/sim/fault_schedule.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace imgiv::sim {
namespace {

FaultSpec imuFault(const std::string& component, double magnitude, double start, double end) {
  FaultSpec f;
  f.sensor = FaultSensor::kImu;
  f.component = component;
  f.magnitude = magnitude;
  f.start_s = start;
  f.end_s = end;
  return f;
}

FaultSpec gnssFault(double start, double end) {
  FaultSpec f;
  f.sensor = FaultSensor::kGnss;
  f.magnitude = 15.0;
  f.select_system = 'G';
  f.select_count = 1;
  f.start_s = start;
  f.end_s = end;
  return f;
}

FaultSpec visionFault(double start, double end) {
  FaultSpec f;
  f.sensor = FaultSensor::kVision;
  f.component = "pixel";
  f.magnitude = 5.0;
  f.axes = {true, true, false};
  f.start_s = start;
  f.end_s = end;
  return f;
}

void addImu(FaultSchedule& s, double start, double end) {
  s.faults.push_back(imuFault("accelerometer", 0.15, start, end));
  s.faults.push_back(imuFault("gyroscope", 0.02, start, end));
}

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

[[noreturn]] void fail(const std::string& path, std::size_t entry, const std::string& what) {
  throw std::runtime_error(path + ": faults[" + std::to_string(entry) + "]: " + what);
}

// component: vector: 'vector', six numbers (accelerometer x, y, z, gyroscope x, y, z); no 'axes'.
void readImuVector(const std::string& path, std::size_t entry, const YAML::Node& n, FaultSpec& f) {
  const YAML::Node v = n["vector"];
  if (!v) fail(path, entry, "component: vector needs 'vector' (accelerometer x, y, z [m/s^2], gyroscope x, y, z [rad/s])");
  if (!v.IsSequence() || v.size() != 6)
    fail(path, entry, "vector: expected 6 numbers (accelerometer x, y, z, gyroscope x, y, z)");
  if (n["axes"]) fail(path, entry, "component: vector takes no 'axes'");
  for (std::size_t a = 0; a < 6; ++a) {
    f.imu_vector[a] = v[a].as<double>();
    if (!std::isfinite(f.imu_vector[a])) fail(path, entry, "vector[" + std::to_string(a) + "] is not a finite number");
  }
}

[[noreturn]] void failLine(const std::string& path, std::size_t line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

// Entry times must increase and every value be finite (what names where they came from).
void checkProfile(const std::vector<GnssProfileEntry>& p, const std::function<void(std::size_t, const std::string&)>& bad) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i].t_s) || !std::isfinite(p[i].pseudorange_m) || !std::isfinite(p[i].doppler_mps))
      bad(i, "not a finite number");
    if (p[i].t_s < 0) bad(i, "t_s is negative (times count from the fault's start)");
    if (i > 0 && !(p[i].t_s > p[i - 1].t_s)) bad(i, "t_s does not increase");
  }
}

// observable: profile: exactly one of 'profile' ([[t_s, pseudorange_m, doppler_mps], ...]) and
// 'profile_file' (relative to the YAML file's folder), and named satellites.
void readGnssProfile(const std::string& path, std::size_t entry, const YAML::Node& n, FaultSpec& f) {
  if (!n["satellites"]) fail(path, entry, "observable: profile needs 'satellites' (the faulty ones, e.g. [G05])");
  if (n["profile"] && n["profile_file"]) fail(path, entry, "give 'profile' or 'profile_file', not both");
  if (n["profile_file"]) {
    std::filesystem::path file = n["profile_file"].as<std::string>();
    if (file.is_relative()) file = std::filesystem::path(path).parent_path() / file;
    f.profile = loadGnssProfile(file.string());
  } else if (const YAML::Node p = n["profile"]) {
    if (!p.IsSequence()) fail(path, entry, "profile: expected a list of [t_s, pseudorange_m, doppler_mps]");
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p[i].IsSequence() || p[i].size() != 3)
        fail(path, entry, "profile[" + std::to_string(i) + "]: expected [t_s, pseudorange_m, doppler_mps]");
      f.profile.push_back({p[i][0].as<double>(), p[i][1].as<double>(), p[i][2].as<double>()});
    }
  } else {
    fail(path, entry, "observable: profile needs 'profile' or 'profile_file'");
  }
  if (f.profile.empty()) fail(path, entry, "profile: no entry");
  checkProfile(f.profile, [&](std::size_t i, const std::string& what) {
    fail(path, entry, "profile[" + std::to_string(i) + "]: " + what);
  });
}

}  // namespace

std::vector<GnssProfileEntry> loadGnssProfile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the GNSS fault profile");
  std::string line;
  if (!std::getline(in, line)) failLine(path, 1, "empty (expected the header t_s,pseudorange_m,doppler_mps)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "t_s,pseudorange_m,doppler_mps") failLine(path, 1, "header '" + line + "' is not t_s,pseudorange_m,doppler_mps");
  std::vector<GnssProfileEntry> out;
  static const char* kFields[3] = {"t_s", "pseudorange_m", "doppler_mps"};
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    double v[3];
    for (int c = 0; c < 3; ++c) {
      if (!std::getline(ss, cell, ',')) failLine(path, n, std::string("missing ") + kFields[c]);
      try {
        std::size_t used = 0;
        v[c] = std::stod(cell, &used);
        if (used != cell.size()) throw std::invalid_argument(cell);
      } catch (const std::exception&) {
        failLine(path, n, std::string(kFields[c]) + " '" + cell + "' is not a number");
      }
    }
    if (std::getline(ss, cell, ',')) failLine(path, n, "more than 3 fields");
    out.push_back({v[0], v[1], v[2]});
    checkProfile(out, [&](std::size_t, const std::string& what) { failLine(path, n, what); });
  }
  if (out.empty()) failLine(path, 2, "no entry");
  return out;
}

double FaultSpec::gnssOffsetAt(double t_s, bool doppler) const {
  const double v = valueAt(t_s);
  if (v == 0.0 || sensor != FaultSensor::kGnss) return 0.0;
  if (observable != "profile") return observable == (doppler ? "doppler" : "pseudorange") ? v : 0.0;
  // The latest entry at or before t_s (a tolerance of 1 µs against the epochs' rounding).
  const GnssProfileEntry* at = nullptr;
  for (const GnssProfileEntry& e : profile)
    if (e.t_s <= t_s - start_s + 1e-6) at = &e;
  if (!at) return 0.0;
  return v * (doppler ? at->doppler_mps : at->pseudorange_m);
}

double FaultSpec::valueAt(double t_s) const {
  if (!activeAt(t_s)) return 0.0;
  if (shape == FaultShape::kStep) return magnitude;
  return magnitude * (t_s - start_s) / (end_s - start_s);
}

std::array<double, 3> FaultSpec::imuOffsetAt(double t_s, bool gyroscope) const {
  std::array<double, 3> out{};
  const double v = valueAt(t_s);
  if (v == 0.0 || sensor != FaultSensor::kImu) return out;
  if (component == "vector") {
    for (int a = 0; a < 3; ++a) out[static_cast<std::size_t>(a)] = v * imu_vector[static_cast<std::size_t>(a + (gyroscope ? 3 : 0))];
    return out;
  }
  if ((component == "gyroscope") != gyroscope) return out;
  for (int a = 0; a < 3; ++a)
    if (axes[static_cast<std::size_t>(a)]) out[static_cast<std::size_t>(a)] = v;
  return out;
}

bool FaultSpec::appliesToFeature(std::int64_t id, std::uint64_t seed) const {
  if (!feature_ids.empty()) {
    for (auto f : feature_ids)
      if (f == id) return true;
    return false;
  }
  if (feature_fraction >= 1.0) return true;
  const double u = static_cast<double>(mix(static_cast<std::uint64_t>(id) ^ mix(seed)) >> 11) * 0x1.0p-53;
  return u < feature_fraction;
}

std::string FaultSpec::label() const {
  switch (sensor) {
    case FaultSensor::kImu: return "imu/" + component;
    case FaultSensor::kGnss: return "gnss/" + observable;
    case FaultSensor::kVision: return "vision";
  }
  return "?";
}

std::string toString(FaultSensor sensor) {
  switch (sensor) {
    case FaultSensor::kImu: return "imu";
    case FaultSensor::kGnss: return "gnss";
    case FaultSensor::kVision: return "vision";
  }
  return "?";
}

std::string toString(FaultShape shape) { return shape == FaultShape::kStep ? "step" : "ramp"; }

FaultSchedule faultsForMode(const std::string& mode) {
  FaultSchedule s;
  s.mode = mode;
  if (mode == "none") {
  } else if (mode == "imu") {  // paper Figs. 5-6
    addImu(s, 270.0, 290.0);
    addImu(s, 1110.0, 1130.0);
  } else if (mode == "gnss") {  // Figs. 7-8
    s.faults.push_back(gnssFault(380.0, 400.0));
    s.faults.push_back(gnssFault(1080.0, 1100.0));
  } else if (mode == "gnss+imu") {  // Fig. 9
    addImu(s, 700.0, 720.0);
    s.faults.push_back(gnssFault(700.0, 720.0));
  } else if (mode == "vision") {  // Figs. 10-11
    s.faults.push_back(visionFault(180.0, 200.0));
    s.faults.push_back(visionFault(1080.0, 1100.0));
  } else if (mode == "vision+imu") {  // Fig. 12
    addImu(s, 700.0, 720.0);
    s.faults.push_back(visionFault(700.0, 720.0));
  } else {
    throw std::invalid_argument("unknown fault mode '" + mode +
                                "' (none, imu, gnss, gnss+imu, vision, vision+imu, or a YAML file)");
  }
  return s;
}

FaultSchedule loadFaults(const std::string& mode_or_file) {
  static const char* kModes[] = {"none", "imu", "gnss", "gnss+imu", "vision", "vision+imu"};
  for (const char* m : kModes)
    if (mode_or_file == m) return faultsForMode(mode_or_file);
  if (std::filesystem::exists(mode_or_file)) return loadFaultFile(mode_or_file);
  return faultsForMode(mode_or_file);  // throws with the list of modes
}

FaultSchedule loadFaultFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": not valid YAML: " + e.what());
  }
  FaultSchedule s;
  s.mode = path;
  const YAML::Node list = root["faults"];
  if (!list) return s;  // an empty file or `faults:` absent: no fault
  if (!list.IsSequence()) throw std::runtime_error(path + ": 'faults' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    FaultSpec f;
    try {
      if (!n["sensor"]) fail(path, i, "missing 'sensor' (imu, gnss or vision)");
      const std::string sensor = n["sensor"].as<std::string>();
      if (!n["start"] || !n["end"]) fail(path, i, "missing 'start' or 'end' (seconds from the start)");
      f.start_s = n["start"].as<double>();
      f.end_s = n["end"].as<double>();
      if (!(f.end_s > f.start_s) || f.start_s < 0) fail(path, i, "needs 0 <= start < end");
      // A GNSS outage removes every observation: it has no magnitude.
      const bool outage = sensor == "gnss" && n["observable"] && n["observable"].as<std::string>() == "outage";
      if (!n["magnitude"] && !outage) fail(path, i, "missing 'magnitude'");
      f.magnitude = n["magnitude"] ? n["magnitude"].as<double>() : 0.0;
      const std::string shape = n["shape"] ? n["shape"].as<std::string>() : "step";
      if (shape == "step") f.shape = FaultShape::kStep;
      else if (shape == "ramp") f.shape = FaultShape::kRamp;
      else fail(path, i, "shape '" + shape + "' is not step or ramp");
      auto readAxes = [&](const char* names) {
        if (!n["axes"]) return;
        f.axes = {false, false, false};
        for (const auto& a : n["axes"]) {
          const std::string ax = a.as<std::string>();
          bool found = false;
          for (int k = 0; names[k]; ++k)
            if (ax.size() == 1 && ax[0] == names[k]) f.axes[k] = found = true;
          if (!found) fail(path, i, "unknown axis '" + ax + "'");
        }
      };
      if (sensor == "imu") {
        f.sensor = FaultSensor::kImu;
        f.component = n["component"] ? n["component"].as<std::string>() : "accelerometer";
        if (f.component != "accelerometer" && f.component != "gyroscope" && f.component != "vector")
          fail(path, i, "component '" + f.component + "' is not accelerometer, gyroscope or vector");
        if (f.component == "vector") readImuVector(path, i, n, f);
        else if (n["vector"]) fail(path, i, "'vector' needs component: vector");
        readAxes("xyz");
      } else if (sensor == "gnss") {
        f.sensor = FaultSensor::kGnss;
        f.observable = n["observable"] ? n["observable"].as<std::string>() : "pseudorange";
        if (f.observable != "pseudorange" && f.observable != "doppler" && f.observable != "profile" &&
            f.observable != "outage")
          fail(path, i, "observable '" + f.observable + "' is not pseudorange, doppler, profile or outage");
        if (f.observable == "profile") readGnssProfile(path, i, n, f);
        else if (n["profile"] || n["profile_file"]) fail(path, i, "'profile' needs observable: profile");
        if (outage) {
          if (n["satellites"] || n["select"]) fail(path, i, "an outage removes every satellite: no 'satellites' or 'select'");
          f.select_count = 0;
        } else if (n["satellites"]) {
          for (const auto& sat : n["satellites"]) f.satellites.push_back(sat.as<std::string>());
        } else {
          const YAML::Node sel = n["select"];
          f.select_count = sel && sel["count"] ? sel["count"].as<int>() : 1;
          const std::string sys = sel && sel["system"] ? sel["system"].as<std::string>() : "G";
          if (sys.size() != 1 || std::string("GREC").find(sys[0]) == std::string::npos)
            fail(path, i, "select.system must be one of G, R, E, C");
          f.select_system = sys[0];
        }
      } else if (sensor == "vision") {
        f.sensor = FaultSensor::kVision;
        f.component = "pixel";
        f.axes = {true, true, false};
        readAxes("uv");
        if (const YAML::Node fe = n["features"]) {
          if (fe.IsScalar()) {
            if (fe.as<std::string>() != "all") fail(path, i, "features must be 'all', {fraction: x} or {ids: [...]}");
          } else if (fe["fraction"]) {
            f.feature_fraction = fe["fraction"].as<double>();
            if (f.feature_fraction < 0 || f.feature_fraction > 1) fail(path, i, "features.fraction must be in [0, 1]");
          } else if (fe["ids"]) {
            for (const auto& id : fe["ids"]) f.feature_ids.push_back(id.as<std::int64_t>());
          } else if (fe["count"]) {
            f.feature_count = fe["count"].as<int>();
            if (f.feature_count < 1) fail(path, i, "features.count must be at least 1");
          } else {
            fail(path, i, "features must be 'all', {fraction: x}, {ids: [...]} or {count: n}");
          }
        }
      } else {
        fail(path, i, "sensor '" + sensor + "' is not imu, gnss or vision");
      }
    } catch (const YAML::Exception& e) {
      fail(path, i, std::string("bad value: ") + e.what());
    }
    s.faults.push_back(f);
  }
  return s;
}

void clipFaultsToDuration(FaultSchedule* schedule, double duration_s, std::ostream* warn) {
  std::vector<FaultSpec> kept;
  for (FaultSpec f : schedule->faults) {
    std::ostringstream msg;
    if (f.start_s >= duration_s) {
      msg << "fault " << f.label() << " " << f.start_s << "-" << f.end_s << " s starts after the end of the run ("
          << duration_s << " s): dropped";
      schedule->dropped.push_back(f);
    } else {
      if (f.end_s > duration_s) {
        msg << "fault " << f.label() << " " << f.start_s << "-" << f.end_s << " s ends after the end of the run ("
            << duration_s << " s): clipped to " << duration_s << " s";
        if (f.shape == FaultShape::kRamp) f.magnitude *= (duration_s - f.start_s) / (f.end_s - f.start_s);
        f.end_s = duration_s;
      }
      kept.push_back(f);
    }
    if (!msg.str().empty()) {
      schedule->warnings.push_back(msg.str());
      if (warn) *warn << "warning: " << msg.str() << "\n";
    }
  }
  schedule->faults = std::move(kept);
}

}  // namespace imgiv::sim
