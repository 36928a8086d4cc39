#include "integrity_evaluation.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace imgiv::app {

namespace {
constexpr double kAfterFault = 5.0;  // s after a fault's end during which its effects may remain
}

std::vector<FaultWindow> readFaultWindows(const std::filesystem::path& path) {
  std::vector<FaultWindow> out;
  if (!std::filesystem::exists(path)) return out;
  YAML::Node y;
  try {
    y = YAML::LoadFile(path.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
  const YAML::Node faults = y["faults"];
  if (!faults || !faults.IsSequence()) return out;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const YAML::Node f = faults[i];
    try {
      FaultWindow w;
      w.sensor = f["sensor"].as<std::string>();
      w.observable = f["observable"] ? f["observable"].as<std::string>() : (f["component"] ? f["component"].as<std::string>() : "");
      if (f["satellites"]) w.satellites = f["satellites"].as<std::vector<std::string>>();
      w.start_s = f["start_gps_s"].as<double>();
      w.end_s = f["end_gps_s"].as<double>();
      out.push_back(std::move(w));
    } catch (const std::exception& e) {
      throw std::runtime_error(path.string() + ": faults[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return out;
}

void writeIntegrityColumns(std::ostream& os, const IntegrityReport& r, bool paper_columns) {
  std::string excluded;
  for (const auto& e : r.excluded) excluded += (excluded.empty() ? "" : ";") + e;
  os << "," << r.evaluated << ",\"" << r.reason << "\"," << r.fault_detected << "," << r.fault_remaining << ",\""
     << excluded << "\"";
  for (const char* b : {"gnss", "imu", "vision"}) {
    auto find = [&](const std::vector<estimator::BlockTestReport>& v) -> const estimator::BlockTestReport* {
      for (const auto& t : v)
        if (t.block == b) return &t;
      return nullptr;
    };
    const estimator::BlockTestReport* f = find(r.first_tests);
    const estimator::BlockTestReport* t = find(r.tests);
    os << ",";
    if (f) os << f->statistic;
    os << ",";
    if (t) os << t->statistic << "," << t->threshold << "," << t->dof;
    else os << ",,";
  }
  for (const auto& m : integrity::allFaultModes()) {
    const auto it = std::find_if(r.modes.begin(), r.modes.end(), [&](const ModePebReport& x) { return x.mode == m.name(); });
    os << ",";
    if (it != r.modes.end()) os << it->hpeb << "," << it->vpeb;
    else os << ",";
  }
  os << ",";
  if (r.evaluated) os << r.hpeb << "," << r.vpeb;
  else os << ",";
  os << "," << r.available;
  if (paper_columns) {
    os << ",";
    if (r.paper_evaluated) os << r.hpeb_paper << "," << r.vpeb_paper;
    else os << ",";
    os << "," << r.available_paper;
  }
}

void IntegrityAccumulator::add(double t, const EpochResult& r, double hpe, bool misleading, bool hazardous) {
  const IntegrityReport& ir = r.integrity;
  if (!ir.evaluated) return;
  int tested = 0;
  for (const auto& b : ir.first_tests) tested += b.dof > 0;
  rows_.push_back({t, ir.fault_detected, ir.available, ir.hpeb, ir.vpeb, hpe, misleading, hazardous, ir.excluded,
                   ir.modes, tested, ir.paper_evaluated, ir.available_paper, ir.hpeb_paper, ir.vpeb_paper,
                   ir.pending_step_h_m});
}

IntegritySummary IntegrityAccumulator::finish(const std::vector<FaultWindow>& faults,
                                              const IntegrityOptions& options) const {
  IntegritySummary s;
  double hpeb_sum = 0, vpeb_sum = 0, hpe_sum = 0, hpeb_paper_sum = 0, vpeb_paper_sum = 0;
  int hpeb_n = 0, vpeb_n = 0, hpe_n = 0, hpeb_paper_n = 0, vpeb_paper_n = 0;
  s.paper_alongside = options.paper_peb_alongside || options.peb == estimator::PebVariant::kPaper;
  std::map<std::string, std::pair<double, int>> mode_sum;
  auto inFault = [&](double t) {
    return std::any_of(faults.begin(), faults.end(),
                       [&](const FaultWindow& f) { return t >= f.start_s - 1e-6 && t <= f.end_s + kAfterFault; });
  };
  for (const Row& r : rows_) {
    ++s.evaluated_epochs;
    s.available_epochs += r.available;
    if (std::isfinite(r.hpeb)) { hpeb_sum += r.hpeb; ++hpeb_n; }
    if (std::isfinite(r.vpeb)) { vpeb_sum += r.vpeb; ++vpeb_n; }
    if (r.hpe >= 0) { hpe_sum += r.hpe; ++hpe_n; }
    s.misleading += r.misleading;
    s.misleading_available += r.misleading && r.available;
    s.hazardous += r.hazardous;
    s.pending_step_h_max = std::max(s.pending_step_h_max, r.pending_step_h);
    s.unconverged_epochs += r.pending_step_h > options.pending_step_note_m;
    if (r.paper_evaluated) {
      ++s.paper_epochs;
      s.available_paper_epochs += r.available_paper;
      if (std::isfinite(r.hpeb_paper)) { hpeb_paper_sum += r.hpeb_paper; ++hpeb_paper_n; }
      if (std::isfinite(r.vpeb_paper)) { vpeb_paper_sum += r.vpeb_paper; ++vpeb_paper_n; }
      if (r.hpe >= 0) {
        s.misleading_paper += r.hpe > r.hpeb_paper;
        s.misleading_paper_available += r.hpe > r.hpeb_paper && r.available_paper;
        s.hazardous_paper += r.hpe > options.hal_m && options.hal_m >= r.hpeb_paper;
      }
    }
    s.detections += r.detected;
    s.excluded += static_cast<int>(r.excluded.size());
    for (const auto& m : r.modes)
      if (std::isfinite(m.hpeb)) { mode_sum[m.mode].first += m.hpeb; ++mode_sum[m.mode].second; }
    if (!inFault(r.t)) {
      ++s.fault_free_epochs;
      s.false_alarms += r.detected;
      s.expected_false_alarms += 1.0 - std::pow(1.0 - options.p_fa, r.tested_blocks);
    }
  }
  s.availability = s.evaluated_epochs ? static_cast<double>(s.available_epochs) / s.evaluated_epochs : 0.0;
  s.hpeb_mean = hpeb_n ? hpeb_sum / hpeb_n : 0.0;
  s.vpeb_mean = vpeb_n ? vpeb_sum / vpeb_n : 0.0;
  s.hpe_mean = hpe_n ? hpe_sum / hpe_n : 0.0;
  s.availability_paper = s.evaluated_epochs ? static_cast<double>(s.available_paper_epochs) / s.evaluated_epochs : 0.0;
  s.hpeb_paper_mean = hpeb_paper_n ? hpeb_paper_sum / hpeb_paper_n : 0.0;
  s.vpeb_paper_mean = vpeb_paper_n ? vpeb_paper_sum / vpeb_paper_n : 0.0;
  for (const auto& [m, v] : mode_sum) s.mode_hpeb_mean[m] = v.first / v.second;
  for (const FaultWindow& f : faults) {
    FaultDetectionReport d;
    d.fault = f;
    std::set<std::string> ex;
    for (const Row& r : rows_) {
      if (r.t < f.start_s - 1e-6 || r.t > f.end_s + kAfterFault) continue;
      if (r.detected && !d.detected && r.t <= f.end_s) {
        d.detected = true;
        d.latency_s = r.t - f.start_s;
      }
      ex.insert(r.excluded.begin(), r.excluded.end());
    }
    d.excluded.assign(ex.begin(), ex.end());
    for (const auto& sat : f.satellites)
      if (ex.count("gnss:" + sat)) d.right_satellite = true;
    s.faults.push_back(std::move(d));
  }
  return s;
}

}  // namespace imgiv::app
