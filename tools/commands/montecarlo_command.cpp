// imgiv montecarlo: calibration of the integrity monitor by counting. The paper's
// risk (1e-7) cannot be checked by counting, so the monitor runs at a testable per-epoch risk
// (default P_HMI 1e-3, P_MD 1e-2) over seeds A..B−1 of a short sports field per fault mode,
// faults inside the run (integrity_validation.h, shortFaultYaml: one window per faulty sensor
// from duration/2). Per mode: evaluated epochs, epochs with HPE > HPEB (misleading), their rate,
// its one-sided Clopper-Pearson upper bound (Boost.Math beta quantile) and the allocated
// horizontal risk horizontal_fraction · P_HMI, pass when the bound does not exceed it. Seeds are
// independent: shards (--seeds 1:101, --seeds 101:201 ...) are combined with --merge.
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <imgiv/app/json_numbers.h>

#include "command_registry.h"
#include "integrity_validation.h"

namespace {

namespace fs = std::filesystem;
namespace val = imgiv::tools::validation;
using imgiv::app::jsonNumber;
using imgiv::app::numberOrNaN;
using nlohmann::ordered_json;

struct Opts {
  std::string out = "out/montecarlo";
  std::string seeds = "1:3";
  double duration = 120.0;
  std::string modes = "all";
  double p_hmi = 1e-3, p_md = 1e-2, p_fa = 1e-5;
  double unallocated_fraction = 0.05;
  double confidence = 0.95;
  int jobs = 1;
  bool no_exclusion = false;
  double time_budget = 1e3;
  bool keep_datasets = false;
  std::vector<std::string> merge;
};

// The configuration a shard's counts depend on (merge refuses shards that differ).
struct Config {
  double duration = 0, p_hmi = 0, p_md = 0, p_fa = 0, unallocated = 0, horizontal_fraction = 0.5;
  bool exclusion = true;
  bool subtract_unallocated = false;
  double confidence = 0.95;
  double allocatedHorizontal() const { return horizontal_fraction * (p_hmi - (subtract_unallocated ? unallocated : 0.0)); }
  bool operator==(const Config&) const = default;
};

struct SeedResult {
  std::string mode;
  std::uint64_t seed = 0;
  long long epochs = 0, misleading = 0, misleading_available = 0, hazardous = 0, available = 0;
  int faults = 0, detected = 0;
  double hpeb_mean = 0, hpe_mean = 0, wall_s = 0;
  std::string out;
};

/// The seeds of one mode summed (the JSON and the Markdown table report the same totals).
struct ModeTotals {
  long long epochs = 0, misleading = 0, misleading_available = 0, hazardous = 0, available = 0;
  int seeds = 0, faults = 0, detected = 0;
};

ModeTotals totalsOf(const std::vector<SeedResult>& results, const std::string& mode) {
  ModeTotals t;
  for (const SeedResult& r : results) {
    if (r.mode != mode) continue;
    ++t.seeds;
    t.epochs += r.epochs;
    t.misleading += r.misleading;
    t.misleading_available += r.misleading_available;
    t.hazardous += r.hazardous;
    t.available += r.available;
    t.faults += r.faults;
    t.detected += r.detected;
  }
  return t;
}

std::string fmt(double x, int digits = 4) {
  std::ostringstream o;
  o << std::setprecision(digits) << x;
  return o.str();
}

ordered_json configJson(const Config& c) {
  return {{"duration_s", jsonNumber(c.duration)},
          {"p_hmi", jsonNumber(c.p_hmi)},
          {"p_md", jsonNumber(c.p_md)},
          {"p_fa", jsonNumber(c.p_fa)},
          {"unallocated_budget", jsonNumber(c.unallocated)},
          {"horizontal_fraction", jsonNumber(c.horizontal_fraction)},
          {"subtract_unallocated", c.subtract_unallocated},
          {"exclusion", c.exclusion},
          {"confidence", jsonNumber(c.confidence)},
          {"allocated_horizontal_risk", jsonNumber(c.allocatedHorizontal())}};
}

ordered_json modeJson(const Config& c, const std::string& mode, const ModeTotals& t) {
  const long long n = t.epochs, k = t.misleading;
  const double upper = val::clopperPearsonUpper(k, n, c.confidence);
  const double epochs = static_cast<double>(n);
  return {{"mode", mode},
          {"seeds", t.seeds},
          {"epochs", n},
          {"misleading", k},
          {"misleading_available", t.misleading_available},
          {"hazardous", t.hazardous},
          {"rate", jsonNumber(n ? static_cast<double>(k) / epochs : 0.0)},
          {"upper_bound", jsonNumber(upper)},
          {"allocated_risk", jsonNumber(c.allocatedHorizontal())},
          {"pass", upper <= c.allocatedHorizontal()},
          {"availability", jsonNumber(n ? static_cast<double>(t.available) / epochs : 0.0)},
          {"faults", t.faults},
          {"faults_detected", t.detected}};
}

ordered_json seedJson(const SeedResult& r) {
  return {{"mode", r.mode},
          {"seed", r.seed},
          {"epochs", r.epochs},
          {"misleading", r.misleading},
          {"misleading_available", r.misleading_available},
          {"hazardous", r.hazardous},
          {"available", r.available},
          {"faults", r.faults},
          {"faults_detected", r.detected},
          {"hpeb_mean_m", jsonNumber(r.hpeb_mean)},
          {"hpe_mean_m", jsonNumber(r.hpe_mean)},
          {"wall_time_s", jsonNumber(r.wall_s)},
          {"out", r.out}};
}

// montecarlo.json: the configuration, the totals of each mode run, and every seed's counts.
std::string toJson(const Config& c, const std::vector<std::string>& modes, const std::vector<SeedResult>& results) {
  ordered_json mode_list = ordered_json::array(), seed_list = ordered_json::array();
  for (const std::string& m : modes) {
    const ModeTotals t = totalsOf(results, m);
    if (t.seeds) mode_list.push_back(modeJson(c, m, t));
  }
  for (const SeedResult& r : results) seed_list.push_back(seedJson(r));
  const ordered_json j = {{"config", configJson(c)}, {"modes", mode_list}, {"per_seed", seed_list}};
  return imgiv::app::jsonText(j);
}

void printTable(const Config& c, const std::vector<std::string>& modes, const std::vector<SeedResult>& results) {
  std::cout << "## Monte Carlo calibration: " << fmt(c.duration) << " s runs, P_HMI " << fmt(c.p_hmi) << " per epoch, P_MD "
            << fmt(c.p_md) << ", P_FA " << fmt(c.p_fa) << (c.exclusion ? ", with exclusion" : ", detection only")
            << "; one-sided " << fmt(100 * c.confidence) << " % Clopper-Pearson bound against the allocated horizontal risk "
            << fmt(c.allocatedHorizontal()) << "\n\n";
  std::cout << "| Mode | Seeds | Epochs | HPE > HPEB (of which available) | Rate | Upper bound | Allocated | Pass | Hazardous | Availability (%) | Faults detected |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : modes) {
    const ModeTotals t = totalsOf(results, m);
    if (!t.seeds) continue;
    const long long n = t.epochs, k = t.misleading, ka = t.misleading_available, h = t.hazardous, a = t.available;
    const int seeds = t.seeds, faults = t.faults, detected = t.detected;
    const double upper = val::clopperPearsonUpper(k, n, c.confidence);
    std::cout << "| " << m << " | " << seeds << " | " << n << " | " << k << " (" << ka << ") | " << fmt(n ? double(k) / double(n) : 0.0, 3)
              << " | " << fmt(upper, 3) << " | " << fmt(c.allocatedHorizontal(), 3) << " | "
              << (upper <= c.allocatedHorizontal() ? "pass" : "**fail**") << " | " << h << " | "
              << fmt(n ? 100.0 * double(a) / double(n) : 0.0, 4) << " | " << detected << " / " << faults << " |\n";
  }
  std::cout << "\n(A fail with no misleading epoch means too few epochs for the bound to reach the allocated risk: "
               "about 3 / risk epochs are needed, "
            << static_cast<long long>(std::ceil(-std::log(1 - c.confidence) / c.allocatedHorizontal()))
            << " per mode here.)\n";
}

// A shard's configuration and seeds. Its mean HPEB / HPE and wall time may be null (undefined):
// they read back as NaN, and are written again as null by the merge.
std::vector<SeedResult> readShard(const std::string& path, Config* config) {
  nlohmann::json j;
  try {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open");
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  try {
    const nlohmann::json& c = j.at("config");
    config->duration = c.at("duration_s").get<double>();
    config->p_hmi = c.at("p_hmi").get<double>();
    config->p_md = c.at("p_md").get<double>();
    config->p_fa = c.at("p_fa").get<double>();
    config->unallocated = c.at("unallocated_budget").get<double>();
    config->horizontal_fraction = c.at("horizontal_fraction").get<double>();
    config->subtract_unallocated = c.at("subtract_unallocated").get<bool>();
    config->exclusion = c.at("exclusion").get<bool>();
    config->confidence = c.at("confidence").get<double>();
    std::vector<SeedResult> out;
    for (const nlohmann::json& r : j.at("per_seed")) {
      SeedResult s;
      s.mode = r.at("mode").get<std::string>();
      s.seed = r.at("seed").get<std::uint64_t>();
      s.epochs = r.at("epochs").get<long long>();
      s.misleading = r.at("misleading").get<long long>();
      s.misleading_available = r.at("misleading_available").get<long long>();
      s.hazardous = r.at("hazardous").get<long long>();
      s.available = r.at("available").get<long long>();
      s.faults = r.at("faults").get<int>();
      s.detected = r.at("faults_detected").get<int>();
      s.hpeb_mean = numberOrNaN(r, "hpeb_mean_m");
      s.hpe_mean = numberOrNaN(r, "hpe_mean_m");
      s.wall_s = numberOrNaN(r, "wall_time_s");
      s.out = r.at("out").get<std::string>();
      out.push_back(s);
    }
    return out;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a montecarlo.json: " + e.what());
  }
}

int merge(const Opts& o) {
  std::vector<SeedResult> all;
  std::set<std::pair<std::string, std::uint64_t>> seen;
  Config config;
  for (std::size_t i = 0; i < o.merge.size(); ++i) {
    Config c;
    for (SeedResult& r : readShard(o.merge[i], &c)) {
      if (!seen.insert({r.mode, r.seed}).second)
        throw std::runtime_error(o.merge[i] + ": mode " + r.mode + " seed " + std::to_string(r.seed) + " is in two shards");
      all.push_back(std::move(r));
    }
    if (i == 0) config = c;
    else if (!(c == config)) throw std::runtime_error(o.merge[i] + ": its config differs from " + o.merge[0] + "'s");
  }
  std::vector<std::string> modes;
  for (const val::PaperMode& m : val::paperModes()) modes.push_back(m.mode);
  fs::create_directories(o.out);
  std::ofstream(fs::path(o.out) / "montecarlo.json") << toJson(config, modes, all);
  printTable(config, modes, all);
  std::cerr << "merged " << o.merge.size() << " shards (" << all.size() << " runs) into "
            << (fs::path(o.out) / "montecarlo.json").string() << "\n";
  return 0;
}

int run(const Opts& o) {
  if (!o.merge.empty()) return merge(o);
  const auto wall0 = std::chrono::steady_clock::now();
  const auto [a, b] = val::parseSeedRange(o.seeds);
  const std::vector<std::string> modes = val::parseModes(o.modes);
  const fs::path out(o.out);
  fs::create_directories(out / "faults");
  for (const std::string& m : modes) std::ofstream(out / "faults" / (m + ".yaml")) << val::shortFaultYaml(m, o.duration);

  Config config;
  config.duration = o.duration;
  config.p_hmi = o.p_hmi;
  config.p_md = o.p_md;
  config.p_fa = o.p_fa;
  config.exclusion = !o.no_exclusion;
  config.confidence = o.confidence;
  imgiv::integrity::RiskConfig risk = imgiv::integrity::RiskConfig::paper();  // the paper's priors
  risk.p_hmi = o.p_hmi;
  risk.unallocated_budget = o.unallocated_fraction * o.p_hmi;
  config.unallocated = risk.unallocated_budget;
  config.horizontal_fraction = risk.horizontal_fraction;
  config.subtract_unallocated = risk.subtract_unallocated;

  std::vector<SeedResult> results;
  for (const std::string& m : modes)
    for (std::uint64_t s = a; s < b; ++s) {
      SeedResult r;
      r.mode = m;
      r.seed = s;
      r.out = (out / "runs" / m / ("seed-" + std::to_string(s))).string();
      results.push_back(r);
    }
  std::mutex log_m;
  std::cerr << "imgiv montecarlo: seeds " << a << ".." << b - 1 << ", " << modes.size() << " modes, " << o.duration
            << " s, " << o.jobs << " jobs, " << results.size() << " runs\n";
  val::runParallel(results.size(), o.jobs, [&](std::size_t i) {
    SeedResult& r = results[i];
    const auto t = std::chrono::steady_clock::now();
    const fs::path data = out / "datasets" / r.mode / ("seed-" + std::to_string(r.seed));
    val::simulateIfMissing(data, (out / "faults" / (r.mode + ".yaml")).string(), r.seed, o.duration);
    imgiv::app::RunOptions ro = val::integrityRun(data.string(), r.out, o.duration, !o.no_exclusion, o.time_budget);
    ro.estimator.integrity.paper_peb_alongside = false;
    ro.estimator.integrity.risk = risk;
    ro.estimator.integrity.p_md = o.p_md;
    ro.estimator.integrity.p_fa = o.p_fa;
    const imgiv::app::RunSummary s = imgiv::app::runDataset(ro);
    if (!o.keep_datasets) fs::remove_all(data);
    const auto& in = s.integrity;
    r.epochs = in.evaluated_epochs;
    r.misleading = in.misleading;
    r.misleading_available = in.misleading_available;
    r.hazardous = in.hazardous;
    r.available = in.available_epochs;
    r.hpeb_mean = in.hpeb_mean;
    r.hpe_mean = in.hpe_mean;
    r.faults = static_cast<int>(in.faults.size());
    for (const auto& f : in.faults) r.detected += f.detected;
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    std::lock_guard<std::mutex> lock(log_m);
    std::cerr << "[" << std::fixed << std::setprecision(0)
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() << " s] " << r.mode
              << " seed " << r.seed << ": " << r.epochs << " epochs, " << r.misleading << " HPE > HPEB, " << std::setprecision(1)
              << r.wall_s << " s" << std::defaultfloat << std::endl;
  });
  std::ofstream(out / "montecarlo.json") << toJson(config, modes, results);
  printTable(config, modes, results);
  std::cerr << "wrote " << (out / "montecarlo.json").string() << " in "
            << fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), 4) << " s\n";
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--out", o->out, "output folder (montecarlo.json, runs/<mode>/seed-N/epochs.csv, faults/)")
      ->capture_default_str();
  app.add_option("--seeds", o->seeds, "A:B, the seeds A, A+1, ..., B-1 (shards: 1:101, 101:201, ...)")->capture_default_str();
  app.add_option("--duration", o->duration, "seconds of each run; the faults start at duration/2")
      ->capture_default_str()->check(CLI::Range(30.0, 1500.0));
  app.add_option("--modes", o->modes, "comma-separated modes (none,gnss,gnss+imu,vision,vision+imu,imu) or all")
      ->capture_default_str();
  app.add_option("--p-hmi", o->p_hmi, "total integrity risk per epoch")->capture_default_str();
  app.add_option("--p-md", o->p_md, "upper limit of every mode's missed-detection probability (each mode: min(this, its P(HMI | F)))")->capture_default_str();
  app.add_option("--p-fa", o->p_fa, "false-alarm probability of each block test")->capture_default_str();
  app.add_option("--unallocated-fraction", o->unallocated_fraction,
                 "budget of the modes left unmonitored, as a fraction of P_HMI (the paper: 5e-9 of 1e-7)")
      ->capture_default_str();
  app.add_option("--confidence", o->confidence, "confidence of the one-sided Clopper-Pearson upper bound")
      ->capture_default_str()->check(CLI::Range(0.5, 0.999999));
  app.add_option("--jobs", o->jobs, "runs in parallel (threads)")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_flag("--no-exclusion", o->no_exclusion, "detection only");
  app.add_option("--time-budget", o->time_budget, "LM time budget per epoch [s]")->capture_default_str();
  app.add_flag("--keep-datasets", o->keep_datasets, "keep the simulated datasets (18 MB per 90 s)");
  app.add_option("--merge", o->merge, "combine these montecarlo.json shards into --out instead of running")
      ->check(CLI::ExistingFile);
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kMonteCarlo{
    "montecarlo", "Integrity risk calibration by counting HPE > HPEB over seeds", setup};

}  // namespace
