#include "imgiv/sim/truth_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "imgiv/core/geodesy.h"
#include "imgiv/csv/csv_table.h"
#include "imgiv/sim/dataset_csv.h"

namespace imgiv::sim {
namespace fs = std::filesystem;
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

[[noreturn]] void fail(const std::string& where, const std::string& field, const std::string& what) {
  throw std::runtime_error(where + ": " + field + ": " + what);
}

// A decimal number that takes the whole token.
double parseNumber(const std::string& token, const std::string& where, const std::string& field) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(token, &used);
  } catch (const std::exception&) {
    fail(where, field, "'" + token + "' is not a number");
  }
  if (used != token.size() || !std::isfinite(v)) fail(where, field, "'" + token + "' is not a number");
  return v;
}

Eigen::Vector3d geodeticDegToEcef(double lat_deg, double lon_deg, double h_m, const std::string& where) {
  if (!(std::fabs(lat_deg) <= 90.0)) fail(where, "lat", "latitude " + std::to_string(lat_deg) + " is not in [-90, 90] degrees");
  if (!(std::fabs(lon_deg) <= 360.0)) fail(where, "lon", "longitude " + std::to_string(lon_deg) + " is not in degrees");
  return geodesy::geodeticToEcef({lat_deg * kDeg, lon_deg * kDeg, h_m});
}

// "A,B,C" after a "static:" prefix.
Eigen::Vector3d threeNumbers(const std::string& text, const std::string& spec) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.size() != 3) throw std::runtime_error("--truth " + spec + ": expected three comma-separated numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = parseNumber(parts[i], "--truth " + spec, "value " + std::to_string(i + 1));
  return v;
}

bool allAtOnePoint(const std::vector<TruthFix>& f) {
  for (const TruthFix& x : f)
    if ((x.p_ecef - f.front().p_ecef).norm() > 1e-3) return false;
  return true;
}

}  // namespace

std::vector<TruthFix> readWeekTowCsv(const std::string& path, const gnss::GnssTime& reference) {
  const csv::TableFormat format{{"week", "tow", "lat", "lon", "h"}};
  std::vector<TruthFix> out;
  csv::forEachRow(path, format, [&](const csv::Row& row) {
    const double first = row.real(0), tow = row.real(1);
    if (!(tow >= 0.0 && tow < gnss::kSecondsPerWeek)) row.fail(1, "not a GPS time of week in seconds");
    int week = 0;
    if (first == tow) {
      // TOW written twice: the week that puts the row nearest the reference.
      week = reference.week();
      const double d = (week * gnss::kSecondsPerWeek + tow) - reference.gpsSeconds();
      if (d > gnss::kSecondsPerWeek / 2) --week;
      if (d < -gnss::kSecondsPerWeek / 2) ++week;
    } else {
      if (first != std::floor(first) || first < 0.0 || first > 1e5) row.fail(0, "not a GPS week number");
      week = static_cast<int>(first);
    }
    const std::string where = path + ":" + std::to_string(row.line());
    const gnss::GnssTime t = gnss::GnssTime::fromWeekTow(week, tow);
    if (!out.empty() && !(out.back().time < t)) row.fail(1, "time does not increase");
    out.push_back({t, geodeticDegToEcef(row.real(2), row.real(3), row.real(4), where)});
  });
  return out;
}

std::vector<TruthFix> readRtklibPos(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<TruthFix> out;
  std::string line, last_header;
  bool ecef = false, known_columns = false;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = path + ":" + std::to_string(n);
    if (line.empty()) continue;
    if (line[0] == '%') {
      last_header = line;
      if (line.find("GPST") != std::string::npos) {
        known_columns = true;
        ecef = line.find("x-ecef") != std::string::npos;
        if (!ecef && line.find("latitude(deg)") == std::string::npos)
          fail(where, "header", "the columns are neither latitude(deg)/longitude(deg)/height(m) nor x/y/z-ecef(m)");
      } else if (line.find("UTC") != std::string::npos || line.find("JST") != std::string::npos) {
        if (line.find("latitude") != std::string::npos || line.find("ecef") != std::string::npos)
          fail(where, "time", "the solution is not in GPST (write it with RTKLIB's time system GPST)");
      }
      continue;
    }
    if (!known_columns) fail(where, "header", "no '%  GPST ...' column header before the first solution line");
    std::istringstream ts(line);
    std::vector<std::string> tok;
    for (std::string t; ts >> t;) tok.push_back(t);
    if (tok.size() < 5) fail(where, "columns", "expected a time and three coordinates, found " + std::to_string(tok.size()) + " fields");
    gnss::GnssTime t;
    if (tok[0].find('/') != std::string::npos) {
      int y = 0, mo = 0, d = 0, h = 0, mi = 0;
      double s = 0;
      char c1 = 0, c2 = 0, c3 = 0, c4 = 0;
      std::istringstream ds(tok[0] + " " + tok[1]);
      if (!(ds >> y >> c1 >> mo >> c2 >> d >> h >> c3 >> mi >> c4 >> s) || c1 != '/' || c2 != '/' || c3 != ':' ||
          c4 != ':' || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || s < 0 || s >= 61)
        fail(where, "GPST", "'" + tok[0] + " " + tok[1] + "' is not yyyy/mm/dd hh:mm:ss.sss");
      t = gnss::GnssTime::fromCalendar(y, mo, d, h, mi, s);
    } else {
      const double week = parseNumber(tok[0], where, "week"), tow = parseNumber(tok[1], where, "tow");
      if (week != std::floor(week) || week < 0) fail(where, "week", "'" + tok[0] + "' is not a GPS week");
      t = gnss::GnssTime::fromWeekTow(static_cast<int>(week), tow);
    }
    Eigen::Vector3d p;
    if (ecef) {
      p = {parseNumber(tok[2], where, "x-ecef"), parseNumber(tok[3], where, "y-ecef"), parseNumber(tok[4], where, "z-ecef")};
    } else {
      p = geodeticDegToEcef(parseNumber(tok[2], where, "latitude"), parseNumber(tok[3], where, "longitude"),
                            parseNumber(tok[4], where, "height"), where);
    }
    if (!out.empty() && !(out.back().time < t)) fail(where, "GPST", "time does not increase");
    out.push_back({t, p});
  }
  if (out.empty()) throw std::runtime_error(path + ": no solution line");
  return out;
}

std::vector<TruthFix> readDatasetGroundTruth(const std::string& path) {
  const fs::path config = fs::path(path).parent_path() / "config.yaml";
  if (!fs::exists(config))
    throw std::runtime_error(path + ": the config.yaml beside it (truth.origin_ecef_m) is missing");
  YAML::Node y;
  try {
    y = YAML::LoadFile(config.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(config.string() + ": " + e.what());
  }
  const YAML::Node o = y["truth"]["origin_ecef_m"];
  if (!o || !o.IsSequence() || o.size() != 3)
    throw std::runtime_error(config.string() + ": truth.origin_ecef_m: missing or not three numbers");
  const Eigen::Vector3d origin(o[0].as<double>(), o[1].as<double>(), o[2].as<double>());
  const double yaw = y["truth"]["yaw_w_to_enu_rad"] ? y["truth"]["yaw_w_to_enu_rad"].as<double>() : 0.0;
  const Eigen::Matrix3d R_ecef_enu = geodesy::rotationEnuToEcef(geodesy::ecefToGeodetic(origin));
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<TruthFix> out;
  for (const GroundTruthRow& r : readGroundTruthCsv(path))
    out.push_back({gnss::GnssTime::fromNanoseconds(r.t_ns), origin + R_ecef_enu * (Rz * r.p_w)});
  return out;
}

ReplayTruth readReplayTruth(const std::string& spec, const gnss::GnssTime& reference) {
  ReplayTruth t;
  t.source = spec;
  if (spec.rfind("static:", 0) == 0) {
    const Eigen::Vector3d v = threeNumbers(spec.substr(7), spec);
    t.is_static = true;
    t.fixes.push_back({reference, geodeticDegToEcef(v[0], v[1], v[2], "--truth " + spec)});
    return t;
  }
  if (spec.rfind("static-ecef:", 0) == 0) {
    const Eigen::Vector3d v = threeNumbers(spec.substr(12), spec);
    if (v.norm() < 6.0e6) throw std::runtime_error("--truth " + spec + ": not an ECEF position near the Earth's surface");
    t.is_static = true;
    t.fixes.push_back({reference, v});
    return t;
  }
  if (!fs::exists(spec)) throw std::runtime_error("--truth " + spec + ": no such file (or static:LAT,LON,H)");
  const std::string ext = fs::path(spec).extension().string();
  if (ext == ".pos") t.fixes = readRtklibPos(spec);
  else if (fs::path(spec).filename() == "groundtruth.csv") t.fixes = readDatasetGroundTruth(spec);
  else t.fixes = readWeekTowCsv(spec, reference);
  if (t.fixes.empty()) throw std::runtime_error(spec + ": no truth row");
  for (std::size_t i = 1; i < t.fixes.size(); ++i)
    if (!(t.fixes[i - 1].time < t.fixes[i].time))
      throw std::runtime_error(spec + ": truth row " + std::to_string(i + 1) + ": time does not increase");
  if (allAtOnePoint(t.fixes)) {
    t.is_static = true;
    t.fixes.resize(1);
  }
  return t;
}

}  // namespace imgiv::sim
