// imgiv table: the paper's Table I. Simulates the sports field in the six fault modes
// of section V (or takes the datasets already in --datasets), runs the smoother with the
// integrity monitor with and without exclusion, each run giving the fused PEB and the paper
// variant's (eqs. 23–29) on the same solution (IntegrityOptions::paper_peb_alongside), and
// prints Table I as Markdown with the paper's numbers beside ours, the before-FDE table, each
// fault's detection and exclusion, false alarms against the expected count, and the checks of
// docs/integrity-validation.md (PASS/FAIL); writes table.md and table.json into --out.
#include <boost/math/distributions/poisson.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <imgiv/app/json_numbers.h>

#include "command_registry.h"
#include "integrity_validation.h"
#include "imu_step_start_names.h"
#include "landmark_exit_names.h"

namespace {

namespace fs = std::filesystem;
namespace val = imgiv::tools::validation;
using imgiv::app::jsonNumber;
using imgiv::app::RunSummary;
using nlohmann::ordered_json;

// The paper's M, the test window of every block (IntegrityOptions' default for all but GNSS).
const int kPapersTestWindow = imgiv::estimator::IntegrityOptions{}.window_epochs;

struct Opts {
  std::string out = "out/table";
  std::string datasets;  // default OUT/datasets
  std::uint64_t seed = 1;
  double duration = 1500.0;
  int jobs = 1;
  std::string modes = "all";
  std::string schedule = "auto";
  double time_budget = 1e3;
  bool vision_fault_single_rows = false;
  bool satellite_fault_single_rows = false;
  bool satellite_fault_over_window = false;
  bool satellite_fault_persisting = false;
  int gnss_integrity_window = imgiv::estimator::IntegrityOptions{}.gnss_window_epochs;
  std::string imu_step_starts = imgiv::tools::imuStepStartsName(imgiv::estimator::IntegrityOptions{}.imu_step_starts);
  std::string imu_fault_shapes = imgiv::tools::imuFaultShapesName(imgiv::estimator::IntegrityOptions{}.imu_fault_ramps);
  std::string landmark_exit = imgiv::tools::landmarkExitName(imgiv::estimator::CameraOptions{}.landmark_exit);
  bool solution_separation = false;
  std::string exclusion_rule = "chi2";
};

struct Run {
  std::string mode;
  bool exclusion = true;
  fs::path dataset, out;
  double t0 = 0;  // dataset start (GPS s)
  RunSummary s;
  double wall_s = 0;
};

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return "∞";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << x;
  return o.str();
}

std::string pct(double f) { return fixed(100.0 * f, 1); }

// P(X ≥ k) for X ~ Poisson(mu): how surprising k false alarms are if the tests are calibrated.
double poissonTail(int k, double mu) {
  if (k <= 0) return 1.0;
  if (mu <= 0) return 0.0;
  return boost::math::cdf(boost::math::complement(boost::math::poisson_distribution<>(mu), k - 1));
}

std::string faultName(const imgiv::app::FaultWindow& f) {
  std::string n = f.sensor;
  if (!f.observable.empty()) n += "/" + f.observable;
  for (const auto& s : f.satellites) n += " " + s;
  return n;
}

struct Check {
  std::string what;
  bool pass;
  std::string detail;
  bool checked = true;  // false: a figure reported beside the checks, not held to them (why in detail)
};

ordered_json runJson(const Run& r) {
  const auto& in = r.s.integrity;
  ordered_json faults = ordered_json::array();
  for (const auto& f : in.faults)
    faults.push_back({{"fault", faultName(f.fault)},
                      {"start_s", jsonNumber(f.fault.start_s - r.t0)},
                      {"end_s", jsonNumber(f.fault.end_s - r.t0)},
                      {"detected", f.detected},
                      {"latency_s", f.detected ? jsonNumber(f.latency_s) : ordered_json(nullptr)},
                      {"right_satellite", f.right_satellite},
                      {"excluded", f.excluded}});
  return {{"mode", r.mode},
          {"exclusion", r.exclusion},
          {"dataset", r.dataset.string()},
          {"out", r.out.string()},
          {"wall_time_s", jsonNumber(r.wall_s)},
          {"h_error_mean_m", jsonNumber(r.s.smoother.h_mean)},
          {"h_error_max_m", jsonNumber(r.s.smoother.h_max)},
          {"integrity_epochs", in.integrity_epochs},
          {"evaluated_epochs", in.evaluated_epochs},
          {"unavailable", in.unavailable_reasons},
          {"risk_total_max", jsonNumber(in.risk_total_max)},
          {"num_satellites", {in.num_satellites_min, in.num_satellites_max}},
          {"fused",
           {{"hpeb_mean_m", jsonNumber(in.hpeb_mean)},
            {"availability", jsonNumber(in.availability)},
            {"misleading", in.misleading},
            {"misleading_available", in.misleading_available},
            {"hazardous", in.hazardous}}},
          {"paper_variant",
           {{"epochs", in.paper_epochs},
            {"hpeb_mean_m", jsonNumber(in.hpeb_paper_mean)},
            {"availability", jsonNumber(in.availability_paper)},
            {"misleading", in.misleading_paper},
            {"misleading_available", in.misleading_paper_available},
            {"hazardous", in.hazardous_paper}}},
          {"solution_separation",
           in.separation ? ordered_json{{"epochs", in.separation_bound.epochs},
                                        {"hpl_mean_m", jsonNumber(in.separation_bound.hpl_mean)},
                                        {"availability", jsonNumber(in.separation_bound.availability)},
                                        {"alarms", in.separation_bound.alarms},
                                        {"misleading", in.separation_bound.misleading},
                                        {"misleading_available", in.separation_bound.misleading_available},
                                        {"hazardous", in.separation_bound.hazardous}}
                         : ordered_json(nullptr)},
          {"detections", in.detections},
          {"exclusions", in.excluded},
          {"fault_free_epochs", in.fault_free_epochs},
          {"false_alarms", in.false_alarms},
          {"expected_false_alarms", jsonNumber(in.expected_false_alarms)},
          {"faults", faults}};
}

// table.json: the options, the paper's numbers of each mode, every run and the checks.
ordered_json tableJson(const Opts& o, const std::string& schedule, double wall_s, const std::vector<std::string>& modes,
                       const std::vector<Run>& runs, const std::vector<Check>& checks) {
  ordered_json paper = ordered_json::array(), run_list = ordered_json::array(), check_list = ordered_json::array();
  for (const std::string& m : modes) {
    const val::PaperMode* p = val::findPaperMode(m);
    paper.push_back({{"mode", p->mode},
                     {"label", p->label},
                     {"avg_error_m", p->avg_error_m},
                     {"avg_peb_m", p->avg_peb_m},
                     {"availability_pct", p->availability_pct}});
  }
  for (const Run& r : runs) run_list.push_back(runJson(r));
  for (const Check& c : checks)
    check_list.push_back({{"check", c.what}, {"checked", c.checked}, {"pass", c.pass}, {"detail", c.detail}});
  return {{"seed", o.seed},
          {"duration_s", jsonNumber(o.duration)},
          {"schedule", schedule},
          {"time_budget_s", jsonNumber(o.time_budget)},
          {"vision_fault_single_rows", o.vision_fault_single_rows},
          {"satellite_fault_single_rows", o.satellite_fault_single_rows},
          {"satellite_fault_over_window", o.satellite_fault_over_window},
          {"satellite_fault_persisting", o.satellite_fault_persisting},
          {"gnss_integrity_window", o.gnss_integrity_window},
          {"imu_step_starts", o.imu_step_starts},
          {"imu_fault_shapes", o.imu_fault_shapes},
          {"landmark_exit", o.landmark_exit},
          {"solution_separation", o.solution_separation},
          {"exclusion", o.exclusion_rule},
          {"jobs", o.jobs},
          {"wall_time_s", jsonNumber(wall_s)},
          {"paper", paper},
          {"runs", run_list},
          {"checks", check_list}};
}

// Solution separation's HPL beside the fused PEB, per mode, with and without exclusion.
template <typename Find>
std::string separationTable(const std::vector<std::string>& modes, const Find& find) {
  std::ostringstream md;
  md << "\n## Solution separation beside the PEB (same epochs and solution)\n\n"
     << "| Fault mode | Run | Avg HPEB fused (m) | Avg HPL_ss (m) | Availability fused (%) | Availability SS (%) | "
        "SS alarms | Misleading fused / SS (of which available) |\n|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : modes)
    for (bool ex : {true, false}) {
      const auto& in = find(m, ex).s.integrity;
      const auto& ss = in.separation_bound;
      md << "| " << m << " | " << (ex ? "FDE" : "detection only") << " | " << fixed(in.hpeb_mean, 2) << " | "
         << fixed(ss.hpl_mean, 2) << " | " << pct(in.availability) << " | " << pct(ss.availability) << " | " << ss.alarms
         << " | " << in.misleading << " (" << in.misleading_available << ") / " << ss.misleading << " ("
         << ss.misleading_available << ") |\n";
    }
  return md.str();
}

int run(const Opts& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::vector<std::string> modes = val::parseModes(o.modes);
  // The paper's faults end by 1130 s (sim/fault_schedule.cpp); shorter runs get short ones.
  std::string schedule = o.schedule;
  if (schedule == "auto") schedule = o.duration >= 1140.0 ? "paper" : "short";
  const fs::path out(o.out);
  const fs::path data_root = o.datasets.empty() ? out / "datasets" : fs::path(o.datasets);
  fs::create_directories(out);
  fs::create_directories(data_root);
  std::mutex log_m;
  auto log = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(log_m);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::cerr << "[" << fixed(t, 0) << " s] " << line << std::endl;
  };
  log("imgiv table: " + std::to_string(modes.size()) + " modes, seed " + std::to_string(o.seed) + ", " +
      fixed(o.duration, 0) + " s, fault schedule " + schedule +
      (schedule == "short" ? " (one fault window per faulty sensor, from duration/2 for min(20 s, duration/6))" : " (the paper's, section V)") +
      ", " + std::to_string(o.jobs) + " jobs, LM time budget " + fixed(o.time_budget, 3) + " s");

  // Datasets.
  val::runParallel(modes.size(), o.jobs, [&](std::size_t i) {
    const std::string& m = modes[i];
    std::string faults = m;
    if (schedule == "short") {
      const fs::path yaml = out / "faults" / (m + ".yaml");
      fs::create_directories(yaml.parent_path());
      std::ofstream(yaml) << val::shortFaultYaml(m, o.duration);
      faults = yaml.string();
    }
    const auto t = std::chrono::steady_clock::now();
    if (val::simulateIfMissing(data_root / m, faults, o.seed, o.duration))
      log("simulated " + (data_root / m).string() + " in " +
          fixed(std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(), 1) + " s");
    else
      log("reusing " + (data_root / m).string());
  });

  // Runs: each mode with and without exclusion.
  std::vector<Run> runs;
  for (const std::string& m : modes)
    for (bool ex : {true, false}) {
      Run r;
      r.mode = m;
      r.exclusion = ex;
      r.dataset = data_root / m;
      r.out = out / "runs" / m / (ex ? "fde" : "no-fde");
      runs.push_back(std::move(r));
    }
  val::runParallel(runs.size(), o.jobs, [&](std::size_t i) {
    Run& r = runs[i];
    r.t0 = val::datasetStartGps(r.dataset);
    const auto t = std::chrono::steady_clock::now();
    imgiv::app::RunOptions ro = val::integrityRun(r.dataset.string(), r.out.string(), o.duration, r.exclusion, o.time_budget);
    ro.estimator.integrity.vision_fault_single_rows = o.vision_fault_single_rows;
    ro.estimator.integrity.satellite_fault_single_rows = o.satellite_fault_single_rows;
    ro.estimator.integrity.satellite_fault_over_window = o.satellite_fault_over_window;
    ro.estimator.integrity.satellite_fault_persisting = o.satellite_fault_persisting;
    ro.estimator.integrity.gnss_window_epochs = o.gnss_integrity_window;
    ro.estimator.integrity.imu_step_starts = imgiv::tools::imuStepStartsFromName(o.imu_step_starts);
    ro.estimator.integrity.imu_fault_ramps = imgiv::tools::imuFaultRampsFromName(o.imu_fault_shapes);
    ro.estimator.camera.landmark_exit = imgiv::tools::landmarkExitFromName(o.landmark_exit);
    ro.estimator.integrity.exclusion_rule = o.exclusion_rule == "separation"
                                                ? imgiv::estimator::ExclusionRule::kSeparation
                                                : imgiv::estimator::ExclusionRule::kChiSquare;
    ro.estimator.integrity.solution_separation = o.solution_separation;
    r.s = imgiv::app::runDataset(ro);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    const auto& in = r.s.integrity;
    log("run " + r.mode + (r.exclusion ? " with" : " without") + " exclusion: " + fixed(r.wall_s, 0) + " s, H " +
        fixed(r.s.smoother.h_mean, 2) + " m, HPEB fused " + fixed(in.hpeb_mean, 2) + " / paper " +
        fixed(in.hpeb_paper_mean, 2) + " m, misleading " + std::to_string(in.misleading) + " / " +
        std::to_string(in.misleading_paper) + " -> " + r.out.string());
  });
  auto find = [&](const std::string& m, bool ex) -> const Run& {
    for (const Run& r : runs)
      if (r.mode == m && r.exclusion == ex) return r;
    throw std::logic_error("no run");
  };

  // The checks of docs/integrity-validation.md.
  std::vector<Check> checks;
  {
    int mis = 0, mis_p = 0;
    std::string where;
    for (const Run& r : runs) {
      mis += r.s.integrity.misleading;
      mis_p += r.s.integrity.misleading_paper;
      if (r.s.integrity.misleading + r.s.integrity.misleading_paper)
        where += " " + r.mode + (r.exclusion ? "/fde" : "/no-fde");
    }
    checks.push_back({"0 misleading epochs (HPE > HPEB), all runs, both PEB variants", mis + mis_p == 0,
                      "fused " + std::to_string(mis) + ", paper variant " + std::to_string(mis_p) + where});
    int mis_a = 0, mis_pa = 0;
    for (const Run& r : runs) {
      mis_a += r.s.integrity.misleading_available;
      mis_pa += r.s.integrity.misleading_paper_available;
    }
    checks.push_back({"0 misleading epochs among those declared available (no alarm, HPEB < AL), all runs",
                      mis_a + mis_pa == 0,
                      "fused " + std::to_string(mis_a) + ", paper variant " + std::to_string(mis_pa)});
    if (o.solution_separation) {
      int mis_ss = 0;
      std::string at;
      for (const Run& r : runs) {
        mis_ss += r.s.integrity.separation_bound.misleading;
        if (r.s.integrity.separation_bound.misleading) at += " " + r.mode + (r.exclusion ? "/fde" : "/no-fde");
      }
      checks.push_back({"0 misleading epochs (HPE > HPL_ss), all runs, solution separation", mis_ss == 0,
                        std::to_string(mis_ss) + at});
    }
    // The fused PEB is the monitor's; the paper variant (eqs. 23-29 literally) is reported beside
    // it, with its own check: its IMU term has the IMU test's λ_a alone, infinite while that test
    // has no redundancy (a few epochs after start and after an IMU exclusion). That check holds in
    // the paper's configuration, the GNSS test over the newest M keyframes like the others; over a
    // longer GNSS test the variant's λ_a and slopes are no longer the paper's, and its
    // availability is reported, not checked.
    const bool papers_gnss_window = o.gnss_integrity_window == kPapersTestWindow;
    for (const bool paper : {false, true}) {
      std::string low;
      bool ok = true;
      for (const std::string& m : modes) {
        const auto& in = find(m, true).s.integrity;
        const double a = paper ? in.availability_paper : in.availability;
        if (a < 0.99) {
          ok = false;
          low += " " + m + " " + pct(a) + " %";
        }
      }
      std::string detail = low.empty() ? "all" : low;
      if (paper && !papers_gnss_window)
        detail += " (not checked: the GNSS test over " +
                  (o.gnss_integrity_window > 0 ? std::to_string(o.gnss_integrity_window) + " keyframes"
                                               : std::string("the smoother's window")) +
                  ", the paper's over " + std::to_string(kPapersTestWindow) + "; --gnss-integrity-window " +
                  std::to_string(kPapersTestWindow) + " checks it)";
      checks.push_back({std::string("availability >= 99 % after exclusion at AL 6 m, ") +
                            (paper ? "paper variant" : "fused PEB (the monitor's)"),
                        ok, detail, !paper || papers_gnss_window});
    }
    bool ok = true;
    std::string lat;
    int n = 0;
    for (const Run& r : runs)
      for (const auto& f : r.s.integrity.faults) {
        ++n;
        if (!f.detected || f.latency_s > 1.0) {
          ok = false;
          lat += " " + r.mode + (r.exclusion ? "/fde " : "/no-fde ") + faultName(f.fault) + " " +
                 (f.detected ? fixed(f.latency_s, 1) + " s" : "missed");
        }
      }
    checks.push_back({"every injected fault detected within 1 s of its start", ok && n > 0,
                      std::to_string(n) + " faults" + lat});
    ok = true;
    n = 0;
    std::string sat;
    for (const Run& r : runs)
      if (r.exclusion)
        for (const auto& f : r.s.integrity.faults)
          if (f.fault.sensor == "gnss") {
            ++n;
            if (!f.right_satellite) {
              ok = false;
              sat += " " + r.mode;
            }
          }
    if (n) checks.push_back({"the right satellite excluded in the GNSS modes", ok, std::to_string(n) + " GNSS faults" + sat});
    // On the fault-free data: in a faulty mode, detections after the fault's end + 5 s are often
    // its after-effects (without exclusion the corrupted rows stay in the window), listed in the
    // false-alarm table but not tested here.
    int fa = 0;
    double exp = 0;
    bool have_none = false;
    for (const Run& r : runs)
      if (r.mode == "none") {
        have_none = true;
        fa += r.s.integrity.false_alarms;
        exp += r.s.integrity.expected_false_alarms;
      }
    const double tail = poissonTail(fa, exp);
    if (have_none)
      checks.push_back({"false alarms on the fault-free mode consistent with P_FA (P(X >= observed) >= 1 % for X ~ "
                        "Poisson(expected), both runs)",
                        tail >= 0.01, std::to_string(fa) + " observed, " + fixed(exp, 4) + " expected, P = " + fixed(tail, 4)});
    {
      bool closed = true;
      std::string open_runs;
      for (const Run& r : runs) {
        const auto& in = r.s.integrity;
        if (!(in.risk_total_max <= in.risk.p_hmi_per_epoch * (1 + 1e-12)) ||
            !(in.budget.total <= in.budget.p_hmi * (1 + 1e-12))) {
          closed = false;
          open_runs += " " + r.mode + (r.exclusion ? "/fde" : "/no-fde");
        }
      }
      checks.push_back({"risk budget closed in every epoch (monitored shares + unmonitored priors <= P_HMI)", closed,
                        open_runs.empty() ? "all" : open_runs});
    }
    ok = true;
    std::string big;
    for (const Run& r : runs)
      if (!(r.s.integrity.hpeb_mean < r.s.integrity.hpeb_paper_mean)) {
        ok = false;
        big += " " + r.mode + (r.exclusion ? "/fde" : "/no-fde") + " (" + fixed(r.s.integrity.hpeb_mean, 2) + " vs " +
               fixed(r.s.integrity.hpeb_paper_mean, 2) + ")";
      }
    checks.push_back({"fused average HPEB < paper variant's in every mode", ok, big.empty() ? "all" : big});
  }

  // Markdown.
  std::ostringstream md;
  md << "## Table I: after fault detection and exclusion (seed " << o.seed << ", " << fixed(o.duration, 0)
     << " s, " << schedule << " fault schedule; exclusion by " << (o.exclusion_rule == "separation" ? "solution separation" : "the χ² tests")
     << "; AL 6 m, per-epoch P_HMI 1e-7, P_FA 1e-5, each mode's P_MD its P(HMI | F); "
        "availability over every keyframe after the start)\n\n";
  md << "| Fault mode | Paper | Avg H error (m) paper | ours | Avg HPEB (m) paper | ours fused | ours paper variant"
        " | Availability (%) paper | ours fused | ours paper variant | Misleading fused / paper variant (of which available) | Epochs |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : modes) {
    const val::PaperMode* p = val::findPaperMode(m);
    const Run& r = find(m, true);
    const auto& in = r.s.integrity;
    md << "| " << m << " | " << p->label << " | " << fixed(p->avg_error_m, 2) << " | " << fixed(r.s.smoother.h_mean, 2)
       << " | " << fixed(p->avg_peb_m, 2) << " | " << fixed(in.hpeb_mean, 2) << " | " << fixed(in.hpeb_paper_mean, 2)
       << " | " << fixed(p->availability_pct, 0) << " | " << pct(in.availability) << " | " << pct(in.availability_paper)
       << " | " << in.misleading << " (" << in.misleading_available << ") / " << in.misleading_paper << " ("
       << in.misleading_paper_available << ") | " << in.integrity_epochs << " |\n";
  }
  md << "\n## Risk budget (per epoch; the run of the largest N_sat)\n\n";
  {
    const Run* widest = &runs.front();
    for (const Run& r : runs)
      if (r.s.integrity.num_satellites_max > widest->s.integrity.num_satellites_max) widest = &r;
    const auto& in = widest->s.integrity;
    md << "P_HMI " << in.risk.p_hmi_per_epoch << " per epoch (" << in.risk.p_hmi_per_hour << " per hour over "
       << in.risk.samples_per_hour << " independent samples, error correlation " << in.risk.error_correlation_s
       << " s; the options were given " << in.risk.unit << "); N_sat " << in.num_satellites_min << "–"
       << in.num_satellites_max << " (" << widest->mode << "), the budget at " << in.num_satellites_max << ":\n\n";
    md << "| Mode | Prior | Monitored | Risk | P(HMI\\|F) H | P_MD H | K H | K V | Note |\n|---|---|---|---|---|---|---|---|---|\n";
    auto sci = [](double x) {
      std::ostringstream os;
      os << std::setprecision(3) << x;
      return os.str();
    };
    for (const auto& l : in.budget.lines)
      md << "| " << l.mode << " | " << sci(l.prior) << " | " << (l.monitored ? "yes" : "no") << " | " << sci(l.risk)
         << " | " << (l.monitored ? sci(l.p_hmi_given_h) : "–") << " | " << (l.monitored ? sci(l.p_md_h) : "–") << " | "
         << (l.monitored ? fixed(l.k_h, 2) : "–") << " | " << (l.monitored ? fixed(l.k_v, 2) : "–") << " | " << l.note
         << " |\n";
    md << "| **sum** | | | " << sci(in.budget.total) << " | | | | | ≤ P_HMI " << sci(in.budget.p_hmi) << " |\n";
    md << "\nSatellite pairs (" << in.budget.pair_count << " at N_sat " << in.num_satellites_max << "): "
       << (in.budget.pairs_monitored ? "monitored" : "not monitored") << ", P(≥ 2 satellites) "
       << (in.budget.pairs_monitored ? "> " : "≤ ") << "P_THRES " << sci(in.budget.p_thres) << "; pair prior "
       << sci(in.budget.pair_prior) << ", unmonitored sum " << sci(in.budget.unmonitored_total) << ".\n";
  }
  md << "\n## Unavailable epochs (after exclusion)\n\n| Fault mode | Keyframes | Available | Unavailable: reason (count) |\n|---|---|---|---|\n";
  for (const std::string& m : modes) {
    const auto& in = find(m, true).s.integrity;
    std::string why;
    for (const auto& [w, n] : in.unavailable_reasons) why += (why.empty() ? "" : "; ") + w + " (" + std::to_string(n) + ")";
    md << "| " << m << " | " << in.integrity_epochs << " | " << in.available_epochs << " | " << (why.empty() ? "–" : why)
       << " |\n";
  }
  md << "\n## Before exclusion (--no-exclusion; the paper's \"before FDE\" figures, no table in the paper)\n\n";
  md << "| Fault mode | Avg H error (m) | Max H error (m) | Avg HPEB fused (m) | Avg HPEB paper variant (m) | Availability fused (%)"
        " | paper variant (%) | Misleading fused / paper variant (of which available) | Hazardous fused / paper variant |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : modes) {
    const Run& r = find(m, false);
    const auto& in = r.s.integrity;
    md << "| " << m << " | " << fixed(r.s.smoother.h_mean, 2) << " | " << fixed(r.s.smoother.h_max, 2) << " | "
       << fixed(in.hpeb_mean, 2) << " | " << fixed(in.hpeb_paper_mean, 2) << " | " << pct(in.availability) << " | "
       << pct(in.availability_paper) << " | " << in.misleading << " (" << in.misleading_available << ") / "
       << in.misleading_paper << " (" << in.misleading_paper_available << ") | " << in.hazardous
       << " / " << in.hazardous_paper << " |\n";
  }
  if (o.solution_separation) md << separationTable(modes, find);
  md << "\n## Detection and exclusion of each injected fault\n\n";
  md << "| Fault mode | Run | Fault | Window (s from start) | Detected | Latency (s) | Excluded during [start, end + 5 s] | Right satellite |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const Run& r : runs)
    for (const auto& f : r.s.integrity.faults) {
      std::string ex;
      for (const auto& e : f.excluded) ex += (ex.empty() ? "" : ", ") + e;
      if (ex.size() > 80) ex = ex.substr(0, 77) + "...";
      md << "| " << r.mode << " | " << (r.exclusion ? "FDE" : "detection only") << " | " << faultName(f.fault) << " | "
         << fixed(f.fault.start_s - r.t0, 0) << "–" << fixed(f.fault.end_s - r.t0, 0) << " | " << (f.detected ? "yes" : "**no**")
         << " | " << (f.detected ? fixed(f.latency_s, 1) : "–") << " | " << (ex.empty() ? "–" : ex) << " | "
         << (f.fault.sensor != "gnss" ? "–" : !r.exclusion ? "– (no exclusion)" : f.right_satellite ? "yes" : "**no**")
         << " |\n";
    }
  md << "\n## False alarms (detections outside every fault window + 5 s)\n\n";
  md << "| Fault mode | Run | Fault-free epochs | False alarms | Expected | P(X ≥ observed) |\n|---|---|---|---|---|---|\n";
  for (const Run& r : runs) {
    const auto& in = r.s.integrity;
    md << "| " << r.mode << " | " << (r.exclusion ? "FDE" : "detection only") << " | " << in.fault_free_epochs << " | "
       << in.false_alarms << " | " << fixed(in.expected_false_alarms, 4) << " | "
       << fixed(poissonTail(in.false_alarms, in.expected_false_alarms), 3) << " |\n";
  }
  md << "\n## Checks\n\n";
  for (const Check& c : checks)
    md << "* " << (!c.checked ? "NOTE" : c.pass ? "PASS" : "**FAIL**") << " " << c.what << ": " << c.detail << "\n";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  md << "\n" << runs.size() << " runs, " << o.jobs << " jobs, " << fixed(wall, 0) << " s wall.\n";
  std::cout << md.str();
  std::ofstream(out / "table.md") << md.str();

  std::ofstream(out / "table.json") << imgiv::app::jsonText(tableJson(o, schedule, wall, modes, runs, checks));
  log("wrote " + (out / "table.md").string() + " and " + (out / "table.json").string());
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--out", o->out, "output folder (table.md, table.json, runs/<mode>/{fde,no-fde}/)")->capture_default_str();
  app.add_option("--datasets", o->datasets,
                 "folder of datasets <mode>/ (one is simulated when missing; default OUT/datasets)");
  app.add_option("--seed", o->seed, "simulation seed")->capture_default_str();
  app.add_option("--duration", o->duration, "seconds of each run (the scenario is 1500 s)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--jobs", o->jobs, "runs in parallel (threads)")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--modes", o->modes, "comma-separated modes (none,gnss,gnss+imu,vision,vision+imu,imu) or all")
      ->capture_default_str();
  app.add_option("--schedule", o->schedule,
                 "faults: paper (section V's times), short (one window from duration/2), auto (paper when the "
                 "run reaches 1140 s)")
      ->check(CLI::IsMember({"auto", "paper", "short"}))->capture_default_str();
  app.add_option("--time-budget", o->time_budget,
                 "LM time budget per epoch [s] (large: the result does not depend on the machine's load)")
      ->capture_default_str();
  app.add_flag("--solution-separation", o->solution_separation,
               "also ARAIM's solution-separation HPL beside the PEB in every run, and a table of both "
               "(IntegrityOptions::solution_separation)");
  app.add_option("--exclusion", o->exclusion_rule,
                 "what detects and chooses the exclusions of the FDE runs: chi2 or separation (implies "
                 "--solution-separation; IntegrityOptions::exclusion_rule)")
      ->check(CLI::IsMember({"chi2", "separation"}))->capture_default_str();
  app.add_flag("--vision-fault-single-rows", o->vision_fault_single_rows,
               "the vision fault one row at a time (IntegrityOptions::vision_fault_single_rows; default: one "
               "feature, one frame, one frame's common offset)");
  app.add_flag("--satellite-fault-single-rows", o->satellite_fault_single_rows,
               "the GNSS fault one row or one satellite's constant bias (IntegrityOptions::"
               "satellite_fault_single_rows; default: any vector on one satellite's rows)");
  app.add_flag("--satellite-fault-over-window", o->satellite_fault_over_window,
               "the GNSS fault any vector on one satellite's rows of the whole smoother's window (IntegrityOptions::"
               "satellite_fault_over_window; default: of the test window)");
  app.add_option("--gnss-integrity-window", o->gnss_integrity_window,
                 "in every run, the keyframes of the GNSS block's test and G hypotheses (0: every keyframe of the "
                 "smoother's window; M: the newest M, the paper's 5; IntegrityOptions::gnss_window_epochs)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--satellite-fault-persisting", o->satellite_fault_persisting,
               "the GNSS faults also include a satellite fault that started at any keyframe of the smoother's window "
               "and persists (IntegrityOptions::satellite_fault_persisting)");
  app.add_option("--imu-step-starts", o->imu_step_starts, imgiv::tools::kImuStepStartsHelp)
      ->check(CLI::IsMember(imgiv::tools::imuStepStartChoices()))
      ->capture_default_str();
  app.add_option("--imu-fault-shapes", o->imu_fault_shapes, imgiv::tools::kImuFaultShapesHelp)
      ->check(CLI::IsMember(imgiv::tools::imuFaultShapeChoices()))
      ->capture_default_str();
  app.add_option("--landmark-exit", o->landmark_exit,
                 "in every run, what becomes of the landmarks anchored in the leaving keyframe: marginalize, "
                 "reanchor or drop (imgiv run --landmark-exit; CameraOptions::landmark_exit; docs/vision.md)")
      ->check(CLI::IsMember(imgiv::tools::landmarkExitChoices()))
      ->capture_default_str();
  return [o] {
    o->solution_separation = o->solution_separation || o->exclusion_rule == "separation";
    return run(*o);
  };
}

const imgiv::tools::CommandRegistration kTable{"table", "The paper's Table I over the six fault modes", setup};

}  // namespace
