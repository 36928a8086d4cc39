// imgiv sweep: fault-magnitude sweeps, the test of a bound where faults are hardest to see. For
// each direction of a mode (sweep_directions.h), each magnitude and each seed A..B−1: the sports
// field simulated with that fault in --fault-window (step or ramp), run with the integrity monitor
// and exclusion; per direction and magnitude the counts over every evaluated epoch and over the
// fault's epochs (start ≤ t < end + 5 s, the faulty rows still in the test window): misleading
// (HPE > HPEB), hazardously misleading (misleading and available: no alarm, HPEB < HAL), alarms
// (a test still failing after exclusion), detections, exclusions, max HPE, min HPEB, and the
// one-sided Clopper-Pearson upper bound of P(HMI | fault) from the fault epochs' count, against
// the mode's allocated conditional risk P(HMI | F_i) from the run's risk budget (summary.json).
// At the paper's risk numbers (default) or at --p-hmi per epoch (the paper's priors). Direction
// "worst" (IMU): per seed a fault-free run first, whose monitor reports its worst step over the
// test window at the first keyframe from the fault's start (IntegrityReport::imu_worst_window);
// the seed's faults are that step scaled to each magnitude (sweep::unitImuStep). Direction
// "worst" (GNSS): the probe's worst satellite fault there (IntegrityReport::gnss_worst), its
// per-keyframe pseudorange and Doppler profile injected from the fault's start, scaled so that
// its largest pseudorange offset is the magnitude in metres (sweep::unitSatelliteProfile).
#include <nlohmann/json.hpp>

#include <array>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <imgiv/app/json_numbers.h>

#include "command_registry.h"
#include "integrity_validation.h"
#include "imu_step_start_names.h"
#include "sweep_directions.h"

namespace {

namespace fs = std::filesystem;
namespace val = imgiv::tools::validation;
namespace sw = imgiv::tools::sweep;
using imgiv::app::jsonNumber;
using imgiv::estimator::EpochStatus;
using nlohmann::ordered_json;

constexpr double kAfterFaultS = 5.0;  // the faulty rows stay in the M = 5 keyframes' test window

struct Opts {
  std::string out = "out/sweep";
  std::string datasets;  // default OUT/datasets
  std::string mode = "gnss";
  std::string directions = "all";
  std::vector<double> magnitudes{0, 10, 20, 30, 40};
  std::string seeds = "1:3";
  double duration = 120.0;
  std::string fault_window = "60:80";
  std::string shape = "step";
  double gyro_per_accel = 0.1;
  double p_hmi = 0.0;  // 0: the paper's numbers
  double unallocated_fraction = 0.05;
  double confidence = 0.95;
  int jobs = 1;
  double time_budget = 1e3;
  bool keep_datasets = false;
  // The G mode's fault hypothesis of every run and of the worst-direction probe (IntegrityOptions).
  bool satellite_fault_single_rows = false;
  bool satellite_fault_over_window = false;
  bool satellite_fault_persisting = false;
  int gnss_integrity_window = imgiv::estimator::IntegrityOptions{}.gnss_window_epochs;
  // The I mode's (IntegrityOptions::imu_step_starts).
  std::string imu_step_starts = imgiv::tools::imuStepStartsName(imgiv::estimator::IntegrityOptions{}.imu_step_starts);
  std::string imu_fault_shapes = imgiv::tools::imuFaultShapesName(imgiv::estimator::IntegrityOptions{}.imu_fault_ramps);
};

struct HmiEpoch {
  std::uint64_t seed = 0;
  double t_s = 0, hpe = 0, hpeb = 0;  // t from the start of the run
};

/// One run's counts, or a direction and magnitude's sums over its seeds.
struct Counts {
  long long epochs = 0, misleading = 0, hmi = 0, available = 0, detections = 0, exclusions = 0;
  long long fault_epochs = 0, fault_misleading = 0, fault_hmi = 0, fault_alarms = 0;
  double hpe_max = 0, hpeb_min = std::numeric_limits<double>::infinity(), ratio_max = 0;
  double fault_hpe_max = 0, fault_hpeb_min = std::numeric_limits<double>::infinity(), fault_ratio_max = 0;
  double allocated = std::numeric_limits<double>::infinity();  // the mode's P(HMI | F) (horizontal)
  std::vector<HmiEpoch> hmi_epochs;
  void add(const Counts& c) {
    epochs += c.epochs, misleading += c.misleading, hmi += c.hmi, available += c.available;
    detections += c.detections, exclusions += c.exclusions;
    fault_epochs += c.fault_epochs, fault_misleading += c.fault_misleading, fault_hmi += c.fault_hmi;
    fault_alarms += c.fault_alarms;
    hpe_max = std::max(hpe_max, c.hpe_max), hpeb_min = std::min(hpeb_min, c.hpeb_min);
    ratio_max = std::max(ratio_max, c.ratio_max), allocated = std::min(allocated, c.allocated);
    fault_hpe_max = std::max(fault_hpe_max, c.fault_hpe_max), fault_hpeb_min = std::min(fault_hpeb_min, c.fault_hpeb_min);
    fault_ratio_max = std::max(fault_ratio_max, c.fault_ratio_max);
    hmi_epochs.insert(hmi_epochs.end(), c.hmi_epochs.begin(), c.hmi_epochs.end());
  }
};

// The monitor's worst fault of a seed's fault-free run at the fault's start: the IMU step, or
// the satellite fault (mode gnss).
struct WorstStep {
  bool found = false;
  double t_s = 0;  // the keyframe's time from the start of the run
  double slope = 0;
  char axis = 'E';
  int keyframes_back = 0;
  std::array<double, 6> unit{};  // sweep::unitImuStep of the reported vector
  std::string satellite;                   // gnss: the faulty satellite
  std::vector<sw::ProfileEntry> profile;   // gnss: sweep::unitSatelliteProfile of the reported fault
};

struct SweepRun {
  sw::Direction direction;
  double magnitude = 0;
  std::uint64_t seed = 0;
  fs::path dataset, out;
  Counts counts;
  std::string faulted;  // what the simulator corrupted (satellite, feature ids), from faults.yaml
  double wall_s = 0;
  WorstStep worst;      // direction "worst": found by the probe run (magnitude 0), injected by the others
  bool probe = false;   // the seed's fault-free run that finds it
};

bool isWorst(const sw::Direction& d) { return std::string(d.name) == "worst"; }

std::string fmt(double x, int digits = 4) {
  std::ostringstream o;
  o << std::setprecision(digits) << x;
  return o.str();
}

sw::FaultWindowSpec parseWindow(const Opts& o) {
  sw::FaultWindowSpec w;
  w.shape = o.shape;
  const auto colon = o.fault_window.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    w.start_s = std::stod(o.fault_window.substr(0, colon));
    w.end_s = std::stod(o.fault_window.substr(colon + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--fault-window: expected START:END in seconds, got '" + o.fault_window + "'");
  }
  if (!(w.end_s > w.start_s) || w.start_s < 0 || w.end_s > o.duration)
    throw std::invalid_argument("--fault-window: needs 0 <= START < END <= --duration");
  return w;
}

// The G and I modes' hypotheses: the same in the probe that finds the worst direction and in the runs
// that inject it.
void setFaultHypotheses(const Opts& o, imgiv::estimator::IntegrityOptions* io) {
  io->satellite_fault_single_rows = o.satellite_fault_single_rows;
  io->satellite_fault_over_window = o.satellite_fault_over_window;
  io->satellite_fault_persisting = o.satellite_fault_persisting;
  io->gnss_window_epochs = o.gnss_integrity_window;
  io->imu_step_starts = imgiv::tools::imuStepStartsFromName(o.imu_step_starts);
  io->imu_fault_ramps = imgiv::tools::imuFaultRampsFromName(o.imu_fault_shapes);
}

// The monitor's risk numbers: the paper's (IntegrityOptions' default), or P_HMI = p per epoch
// with the paper's priors and the unallocated budget a fraction of it (as imgiv montecarlo).
void setRisk(const Opts& o, imgiv::estimator::IntegrityOptions* io) {
  if (o.p_hmi <= 0) return;
  io->risk = imgiv::integrity::RiskConfig::paper();
  io->risk.p_hmi = o.p_hmi;
  io->risk.unallocated_budget = o.unallocated_fraction * o.p_hmi;
}

// The budget line of the faulty sensor's single-fault mode ("G", "I", "V").
double allocatedConditional(const imgiv::app::IntegritySummary& in, const std::string& mode) {
  const std::string line = mode == "gnss" ? "G" : mode == "imu" ? "I" : "V";
  for (const auto& l : in.budget.lines)
    if (l.mode == line) return l.p_hmi_given_h;
  return std::numeric_limits<double>::quiet_NaN();
}

std::string faultedOf(const fs::path& dataset) {
  std::ifstream in(dataset / "faults.yaml");
  std::string line, out;
  while (std::getline(in, line)) {
    const auto at = line.find_first_not_of(' ');
    if (at == std::string::npos) continue;
    if (line.compare(at, 11, "satellites:") == 0 || line.compare(at, 12, "feature_ids:") == 0 ||
        line.compare(at, 17, "feature_fraction:") == 0)
      out += (out.empty() ? "" : "; ") + line.substr(at);
  }
  return out;
}

// A worst satellite fault's rows as a profile: per keyframe (from the first) its pseudorange
// and Doppler offsets.
std::vector<sw::ProfileEntry> profileOf(const imgiv::estimator::MeasurementWorstFault& f) {
  std::map<double, sw::ProfileEntry> by_time;
  for (const imgiv::estimator::WorstFaultRow& r : f.rows) {
    sw::ProfileEntry& e = by_time[r.t_s];
    (r.kind == 'p' ? e.pseudorange_m : e.doppler_mps) += r.value;
  }
  std::vector<sw::ProfileEntry> out;
  for (auto& [t, e] : by_time) {
    e.t_s = t - by_time.begin()->first;
    out.push_back(e);
  }
  return sw::unitSatelliteProfile(out);
}

// The probe's worst fault: the first evaluated keyframe at or after the fault's start with one
// (imu: the step over the whole test window; gnss: the satellite fault).
void keepWorstStep(const imgiv::estimator::EpochResult& e, double since, const sw::FaultWindowSpec& w, const Opts& o,
                   WorstStep& out) {
  if (out.found || !e.keyframe || !e.integrity.evaluated || since < w.start_s - 1e-6) return;
  if (o.mode == "gnss") {
    const imgiv::estimator::MeasurementWorstFault& g = e.integrity.gnss_worst;
    if (!g.valid) return;
    out.found = true;
    out.t_s = since;
    out.slope = g.slope;
    out.axis = g.axis;
    out.satellite = g.group;
    out.profile = profileOf(g);
    return;
  }
  const imgiv::estimator::ImuWorstStep& s = e.integrity.imu_worst_window;
  if (!s.valid) return;
  out = {true, since, s.slope, s.axis, s.keyframes_back, sw::unitImuStep(s.vector, o.gyro_per_accel), "", {}};
}

// Simulates and runs one seed; the fault epochs' counts from the epochs as they come out.
void runOne(const Opts& o, const sw::FaultWindowSpec& w, SweepRun* r) {
  const auto t = std::chrono::steady_clock::now();
  const fs::path faults = r->dataset.string() + ".faults.yaml";
  fs::create_directories(r->dataset.parent_path());
  if (r->probe) std::ofstream(faults) << "# imgiv sweep: the fault-free run that finds the worst direction\nfaults: []\n";
  else if (isWorst(r->direction) && o.mode == "gnss")
    std::ofstream(faults) << sw::worstGnssFaultYaml(r->worst.satellite, r->worst.profile, r->magnitude, w);
  else if (isWorst(r->direction)) std::ofstream(faults) << sw::worstImuFaultYaml(r->worst.unit, r->magnitude, w);
  else std::ofstream(faults) << sw::faultYaml(r->direction, r->magnitude, o.gyro_per_accel, w);
  val::simulateIfMissing(r->dataset, faults.string(), r->seed, o.duration);
  const double t0 = val::datasetStartGps(r->dataset);
  r->faulted = faultedOf(r->dataset);
  imgiv::app::RunOptions ro = val::integrityRun(r->dataset.string(), r->out.string(), o.duration, true, o.time_budget);
  ro.estimator.integrity.paper_peb_alongside = false;
  setRisk(o, &ro.estimator.integrity);
  setFaultHypotheses(o, &ro.estimator.integrity);
  ro.worst_directions = r->probe;
  Counts& c = r->counts;
  ro.on_epoch = [&](const imgiv::estimator::EpochResult& e, const Eigen::Vector3d* truth) {
    const auto& ir = e.integrity;
    if (r->probe) keepWorstStep(e, e.t_s - t0, w, o, r->worst);
    const bool solved = e.status == EpochStatus::kOk || e.status == EpochStatus::kDegraded;
    if (!ir.evaluated || !solved || !truth || !e.has_position) return;  // as IntegrityAccumulator counts
    if (imgiv::app::answeredBeforeYawAlignment(e)) return;  // the SPP's, apart (summary.json)
    const double hpe = (e.position_enu - *truth).head<2>().norm(), since = e.t_s - t0;
    c.hpe_max = std::max(c.hpe_max, hpe);
    c.hpeb_min = std::min(c.hpeb_min, ir.hpeb);
    c.ratio_max = std::max(c.ratio_max, hpe / ir.hpeb);
    if (hpe > ir.hpeb && ir.available) c.hmi_epochs.push_back({r->seed, since, hpe, ir.hpeb});
    if (since < w.start_s || since >= w.end_s + kAfterFaultS) return;
    ++c.fault_epochs;
    c.fault_misleading += hpe > ir.hpeb;
    c.fault_hmi += hpe > ir.hpeb && ir.available;
    c.fault_alarms += ir.fault_remaining;
    c.fault_hpe_max = std::max(c.fault_hpe_max, hpe);
    c.fault_hpeb_min = std::min(c.fault_hpeb_min, ir.hpeb);
    c.fault_ratio_max = std::max(c.fault_ratio_max, hpe / ir.hpeb);
  };
  const imgiv::app::RunSummary s = imgiv::app::runDataset(ro);
  if (!o.keep_datasets) {
    fs::remove_all(r->dataset);
    fs::remove(faults);
  }
  const auto& in = s.integrity;
  c.epochs = in.evaluated_epochs;
  c.misleading = in.misleading;
  c.hmi = in.misleading_available;
  c.available = in.available_epochs;
  c.detections = in.detections;
  c.exclusions = in.excluded;
  c.allocated = allocatedConditional(in, o.mode);
  r->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

ordered_json countsJson(const Counts& c, double confidence) {
  const double upper = val::clopperPearsonUpper(c.fault_hmi, c.fault_epochs, confidence);
  ordered_json hmi = ordered_json::array();
  for (const HmiEpoch& h : c.hmi_epochs)
    hmi.push_back({{"seed", h.seed}, {"t_s", jsonNumber(h.t_s)}, {"hpe_m", jsonNumber(h.hpe)}, {"hpeb_m", jsonNumber(h.hpeb)}});
  return {{"epochs", c.epochs},
          {"misleading", c.misleading},
          {"hazardously_misleading", c.hmi},
          {"available", c.available},
          {"detections", c.detections},
          {"exclusions", c.exclusions},
          {"fault_epochs", c.fault_epochs},
          {"fault_misleading", c.fault_misleading},
          {"fault_hazardously_misleading", c.fault_hmi},
          {"fault_alarms", c.fault_alarms},
          {"hpe_max_m", jsonNumber(c.hpe_max)},
          {"hpeb_min_m", jsonNumber(c.hpeb_min)},
          {"hpe_over_hpeb_max", jsonNumber(c.ratio_max)},
          {"fault_hpe_max_m", jsonNumber(c.fault_hpe_max)},
          {"fault_hpeb_min_m", jsonNumber(c.fault_hpeb_min)},
          {"fault_hpe_over_hpeb_max", jsonNumber(c.fault_ratio_max)},
          {"p_hmi_given_fault_upper", jsonNumber(upper)},
          {"allocated_p_hmi_given_fault", jsonNumber(c.allocated)},
          {"pass", upper <= c.allocated},
          {"testable", c.fault_hmi > 0 || upper <= c.allocated},
          {"hmi_epochs", hmi}};
}

ordered_json worstJson(const WorstStep& s) {
  ordered_json j = {{"t_s", jsonNumber(s.t_s)}, {"axis", std::string(1, s.axis)}, {"slope", jsonNumber(s.slope)}};
  if (!s.satellite.empty()) {
    ordered_json profile = ordered_json::array();
    for (const sw::ProfileEntry& e : s.profile)
      profile.push_back({jsonNumber(e.t_s), jsonNumber(e.pseudorange_m), jsonNumber(e.doppler_mps)});
    j["satellite"] = s.satellite;
    j["unit_profile"] = profile;  // [t_s from the first keyframe, pseudorange m, Doppler m/s] at magnitude 1
    return j;
  }
  ordered_json unit = ordered_json::array();
  for (double x : s.unit) unit.push_back(jsonNumber(x));
  j["keyframes_back"] = s.keyframes_back;
  j["unit_step"] = unit;
  return j;
}

ordered_json runJson(const SweepRun& r, double confidence) {
  ordered_json j = {{"direction", r.direction.name}, {"magnitude", jsonNumber(r.magnitude)}, {"seed", r.seed},
                    {"out", r.out.string()},          {"faulted", r.faulted},                   {"wall_time_s", jsonNumber(r.wall_s)}};
  if (isWorst(r.direction)) j["worst_step"] = worstJson(r.worst);
  j.update(countsJson(r.counts, confidence));
  return j;
}

struct Cell {
  sw::Direction direction;
  double magnitude;
  Counts sum;
  int seeds = 0;
};

std::vector<Cell> cellsOf(const std::vector<SweepRun>& runs) {
  std::vector<Cell> cells;
  for (const SweepRun& r : runs) {
    auto it = std::find_if(cells.begin(), cells.end(), [&](const Cell& c) {
      return std::string(c.direction.name) == r.direction.name && c.magnitude == r.magnitude;
    });
    if (it == cells.end()) it = cells.insert(cells.end(), Cell{r.direction, r.magnitude, Counts{}, 0});
    it->sum.add(r.counts);
    ++it->seeds;
  }
  return cells;
}

ordered_json configJson(const Opts& o, const sw::FaultWindowSpec& w) {
  return {{"mode", o.mode},
          {"seeds", o.seeds},
          {"duration_s", jsonNumber(o.duration)},
          {"fault_start_s", jsonNumber(w.start_s)},
          {"fault_end_s", jsonNumber(w.end_s)},
          {"fault_epochs_until_s", jsonNumber(w.end_s + kAfterFaultS)},
          {"shape", w.shape},
          {"gyro_per_accel", jsonNumber(o.gyro_per_accel)},
          {"risk", o.p_hmi > 0 ? "p_hmi " + fmt(o.p_hmi) + " per epoch, the paper's priors" : std::string("the paper's")},
          {"p_hmi", o.p_hmi > 0 ? jsonNumber(o.p_hmi) : jsonNumber(imgiv::integrity::RiskConfig::paper().p_hmi)},
          {"confidence", jsonNumber(o.confidence)},
          {"exclusion", true},
          {"satellite_fault_single_rows", o.satellite_fault_single_rows},
          {"satellite_fault_over_window", o.satellite_fault_over_window},
          {"satellite_fault_persisting", o.satellite_fault_persisting},
          {"gnss_integrity_window", o.gnss_integrity_window},
          {"imu_step_starts", o.imu_step_starts},
          {"imu_fault_shapes", o.imu_fault_shapes}};
}

// sweep.json (config, one entry per direction and magnitude, every run) and magnitude-M.csv.
void writeOutputs(const Opts& o, const sw::FaultWindowSpec& w, const std::vector<SweepRun>& runs,
                  const std::vector<Cell>& cells) {
  ordered_json results = ordered_json::array(), run_list = ordered_json::array();
  for (const Cell& c : cells) {
    ordered_json j = {{"direction", c.direction.name}, {"what", c.direction.what}, {"magnitude", jsonNumber(c.magnitude)},
                      {"seeds", c.seeds}};
    j.update(countsJson(c.sum, o.confidence));
    results.push_back(j);
  }
  for (const SweepRun& r : runs) run_list.push_back(runJson(r, o.confidence));
  const ordered_json j = {{"config", configJson(o, w)}, {"results", results}, {"runs", run_list}};
  std::ofstream(fs::path(o.out) / "sweep.json") << imgiv::app::jsonText(j);
  for (double m : o.magnitudes) {
    std::ofstream csv(fs::path(o.out) / ("magnitude-" + fmt(m, 6) + ".csv"));
    csv << "direction,magnitude,seed,epochs,misleading,hazardously_misleading,available,detections,exclusions,"
           "fault_epochs,fault_misleading,fault_hazardously_misleading,fault_alarms,hpe_max_m,hpeb_min_m,hpe_over_hpeb_max,"
           "fault_hpe_max_m,fault_hpeb_min_m,fault_hpe_over_hpeb_max,allocated_p_hmi_given_fault,out\n";
    csv << std::setprecision(10);
    for (const SweepRun& r : runs) {
      if (r.magnitude != m) continue;
      const Counts& c = r.counts;
      csv << r.direction.name << "," << r.magnitude << "," << r.seed << "," << c.epochs << "," << c.misleading << ","
          << c.hmi << "," << c.available << "," << c.detections << "," << c.exclusions << "," << c.fault_epochs << ","
          << c.fault_misleading << "," << c.fault_hmi << "," << c.fault_alarms << "," << c.hpe_max << "," << c.hpeb_min
          << "," << c.ratio_max << "," << c.fault_hpe_max << "," << c.fault_hpeb_min << "," << c.fault_ratio_max << ","
          << c.allocated << "," << r.out.string() << "\n";
    }
  }
}

// A bound above the allocation with no HMI counted says only that there were too few epochs.
std::string verdict(long long hmi, double upper, double allocated) {
  if (upper <= allocated) return "pass";
  return hmi > 0 ? "**fail**" : "too few epochs";
}

void printTable(const Opts& o, const sw::FaultWindowSpec& w, const std::vector<Cell>& cells) {
  std::cout << "## Fault-magnitude sweep: mode " << o.mode << ", " << w.shape << " " << fmt(w.start_s) << "-" << fmt(w.end_s)
            << " s of " << fmt(o.duration) << " s runs, seeds " << o.seeds << ", risk "
            << (o.p_hmi > 0 ? "P_HMI " + fmt(o.p_hmi) + " per epoch" : std::string("the paper's")) << "; one-sided "
            << fmt(100 * o.confidence) << " % Clopper-Pearson bound of P(HMI | fault) over the fault epochs ("
            << fmt(w.start_s) << "-" << fmt(w.end_s + kAfterFaultS) << " s)\n\n";
  std::cout << "| Direction | Magnitude | Epochs | HPE > HPEB | HMI | Fault epochs | Fault HMI | Alarms | Exclusions "
               "| Max HPE (m) | Min HPEB (m) | Max HPE/HPEB | Fault: max HPE | min HPEB | max HPE/HPEB | CP bound | Allocated | Pass |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Cell& c : cells) {
    const Counts& s = c.sum;
    const double upper = val::clopperPearsonUpper(s.fault_hmi, s.fault_epochs, o.confidence);
    std::cout << "| " << c.direction.name << " | " << fmt(c.magnitude) << " | " << s.epochs << " | " << s.misleading << " | "
              << s.hmi << " | " << s.fault_epochs << " | " << s.fault_hmi << " | " << s.fault_alarms << " | " << s.exclusions
              << " | " << fmt(s.hpe_max, 3) << " | " << fmt(s.hpeb_min, 3) << " | " << fmt(s.ratio_max, 3) << " | "
              << fmt(s.fault_hpe_max, 3) << " | " << fmt(s.fault_hpeb_min, 3) << " | " << fmt(s.fault_ratio_max, 3) << " | "
              << fmt(upper, 3) << " | " << fmt(s.allocated, 3) << " | " << verdict(s.fault_hmi, upper, s.allocated) << " |\n";
  }
  for (const Cell& c : cells)
    for (const HmiEpoch& h : c.sum.hmi_epochs)
      std::cout << "\nHMI: " << c.direction.name << " magnitude " << fmt(c.magnitude) << " seed " << h.seed << " t "
                << fmt(h.t_s, 6) << " s: HPE " << fmt(h.hpe) << " m > HPEB " << fmt(h.hpeb) << " m, no alarm";
  std::cout << "\n";
}

void runAll(const Opts& o, const sw::FaultWindowSpec& w, std::vector<SweepRun*> runs,
            std::chrono::steady_clock::time_point wall0) {
  std::mutex log_m;
  val::runParallel(runs.size(), o.jobs, [&](std::size_t i) {
    SweepRun& r = *runs[i];
    runOne(o, w, &r);
    std::lock_guard<std::mutex> lock(log_m);
    std::cerr << "[" << fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), 5) << " s] "
              << r.direction.name << (r.probe ? " (fault-free probe)" : "") << " " << fmt(r.magnitude) << " seed " << r.seed
              << ": " << r.counts.epochs << " epochs, " << r.counts.misleading << " HPE > HPEB, " << r.counts.hmi
              << " HMI, " << fmt(r.wall_s, 3) << " s" << std::endl;
  });
}

// Direction "worst": each seed's fault-free probe run first; its worst step goes to the seed's
// runs, and its counts are the seed's run at magnitude 0. Returns the runs left to do.
std::vector<SweepRun*> runWorstProbes(const Opts& o, const sw::FaultWindowSpec& w, std::vector<SweepRun>& runs,
                                      const fs::path& data, const fs::path& out,
                                      std::chrono::steady_clock::time_point wall0) {
  std::vector<SweepRun*> rest;
  std::map<std::uint64_t, SweepRun> probes;
  for (SweepRun& r : runs) {
    if (!isWorst(r.direction)) rest.push_back(&r);
    else if (!probes.count(r.seed)) {
      const fs::path cell = fs::path("worst") / "probe" / ("seed-" + std::to_string(r.seed));
      probes[r.seed] = {r.direction, 0.0, r.seed, data / o.mode / cell, out / "runs" / o.mode / cell, Counts{}, "", 0, {}, true};
    }
  }
  std::vector<SweepRun*> todo;
  for (auto& [seed, p] : probes) todo.push_back(&p);
  runAll(o, w, todo, wall0);
  for (SweepRun& r : runs) {
    if (!isWorst(r.direction)) continue;
    const SweepRun& p = probes.at(r.seed);
    if (!p.worst.found)
      throw std::runtime_error("sweep --direction worst: seed " + std::to_string(r.seed) + ": the fault-free run (" +
                               p.out.string() + ") reported no worst " + (o.mode == "gnss" ? "satellite fault" : "IMU step") +
                               " from " + fmt(w.start_s) + " s on");
    if (r.magnitude == 0.0) r = p;
    else {
      r.worst = p.worst;
      rest.push_back(&r);
    }
  }
  return rest;
}

int run(const Opts& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const sw::FaultWindowSpec w = parseWindow(o);
  const auto [a, b] = val::parseSeedRange(o.seeds);
  const std::vector<sw::Direction> dirs = sw::parseDirections(o.mode, o.directions);
  const fs::path out(o.out), data = o.datasets.empty() ? out / "datasets" : fs::path(o.datasets);
  fs::create_directories(out);
  std::vector<SweepRun> runs;
  for (const sw::Direction& d : dirs)
    for (double m : o.magnitudes)
      for (std::uint64_t s = a; s < b; ++s) {
        const fs::path cell = fs::path(d.name) / (w.shape + "-" + fmt(m, 6)) / ("seed-" + std::to_string(s));
        runs.push_back({d, m, s, data / o.mode / cell, out / "runs" / o.mode / cell, Counts{}, "", 0, {}, false});
      }
  std::cerr << "imgiv sweep: mode " << o.mode << ", " << dirs.size() << " directions x " << o.magnitudes.size()
            << " magnitudes x " << b - a << " seeds = " << runs.size() << " runs, " << o.jobs << " jobs\n";
  runAll(o, w, runWorstProbes(o, w, runs, data, out, wall0), wall0);
  const std::vector<Cell> cells = cellsOf(runs);
  writeOutputs(o, w, runs, cells);
  printTable(o, w, cells);
  std::cerr << "wrote " << (out / "sweep.json").string() << "\n";
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--out", o->out, "output folder (sweep.json, magnitude-M.csv, runs/MODE/DIRECTION/SHAPE-M/seed-N/)")
      ->capture_default_str();
  app.add_option("--datasets", o->datasets, "where the simulated datasets go (default OUT/datasets; kept ones are reused)");
  app.add_option("--mode", o->mode, "the faulty sensor")->capture_default_str()->check(CLI::IsMember({"gnss", "imu", "vision"}));
  app.add_option("--direction", o->directions,
                 "comma-separated directions or all; gnss: G,C,E,R (one satellite of the constellation),worst (the "
                 "monitor's own worst satellite fault, found per seed by a fault-free run); imu: accel-x,"
                 "accel-y,accel-z,gyro-x,gyro-y,gyro-z,accel+gyro,worst (the monitor's own worst step, found per seed by a "
                 "fault-free run); vision: one,half,every (features)")
      ->capture_default_str();
  app.add_option("--magnitudes", o->magnitudes,
                 "fault magnitudes: m (gnss; worst: the largest pseudorange offset), m/s² (imu; worst: max(|accel| "
                 "[m/s²], |gyro| / gyro-per-accel)), px (vision)")
      ->delimiter(',')->capture_default_str();
  app.add_option("--seeds", o->seeds, "A:B, the seeds A, A+1, ..., B-1")->capture_default_str();
  app.add_option("--duration", o->duration, "seconds of each run")->capture_default_str()->check(CLI::Range(30.0, 1500.0));
  app.add_option("--fault-window", o->fault_window, "START:END of the fault, seconds from the start")->capture_default_str();
  app.add_option("--shape", o->shape, "step, or ramp (0 at START to the magnitude at END)")
      ->capture_default_str()->check(CLI::IsMember({"step", "ramp"}));
  app.add_option("--gyro-per-accel", o->gyro_per_accel, "imu: gyroscope fault [rad/s] per magnitude unit [m/s²]")
      ->capture_default_str();
  app.add_option("--p-hmi", o->p_hmi, "total integrity risk per epoch with the paper's priors (default: the paper's numbers)");
  app.add_option("--unallocated-fraction", o->unallocated_fraction, "with --p-hmi: the unmonitored modes' budget / P_HMI")
      ->capture_default_str();
  app.add_option("--confidence", o->confidence, "confidence of the one-sided Clopper-Pearson upper bound")
      ->capture_default_str()->check(CLI::Range(0.5, 0.999999));
  app.add_option("--jobs", o->jobs, "runs in parallel (threads)")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--time-budget", o->time_budget, "LM time budget per epoch [s]")->capture_default_str();
  app.add_flag("--satellite-fault-single-rows", o->satellite_fault_single_rows,
               "the G mode's fault is one row or one satellite's constant bias, in every run and the probe "
               "(IntegrityOptions::satellite_fault_single_rows)");
  app.add_flag("--satellite-fault-over-window", o->satellite_fault_over_window,
               "the G mode's fault is any vector on one satellite's rows of the whole smoother's window, in every run "
               "and the probe (IntegrityOptions::satellite_fault_over_window)");
  app.add_flag("--satellite-fault-persisting", o->satellite_fault_persisting,
               "the G mode's faults also include a satellite fault that started at any keyframe of the smoother's window "
               "and persists, in every run and the probe (IntegrityOptions::satellite_fault_persisting)");
  app.add_option("--imu-step-starts", o->imu_step_starts, imgiv::tools::kImuStepStartsHelp)
      ->check(CLI::IsMember(imgiv::tools::imuStepStartChoices()))
      ->capture_default_str();
  app.add_option("--imu-fault-shapes", o->imu_fault_shapes, imgiv::tools::kImuFaultShapesHelp)
      ->check(CLI::IsMember(imgiv::tools::imuFaultShapeChoices()))
      ->capture_default_str();
  app.add_option("--gnss-integrity-window", o->gnss_integrity_window,
                 "in every run and the probe, the keyframes of the GNSS block's test and G hypotheses (0: every "
                 "keyframe of the smoother's window; M: the newest M, the paper's 5; IntegrityOptions::gnss_window_epochs)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--keep-datasets", o->keep_datasets, "keep the simulated datasets (reused by a later sweep)");
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kSweep{
    "sweep", "Fault-magnitude sweeps: HPE against HPEB and P(HMI | fault) per fault direction and magnitude", setup};

}  // namespace
