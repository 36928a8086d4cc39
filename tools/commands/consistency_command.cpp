// imgiv consistency: is the estimator's covariance the size of its error? An ensemble over
// seeds: each seed's sports field is simulated (the faults of --faults, none by default) and run
// through the estimator as `imgiv run --integrity` does, and every output epoch with a truth adds
// its ENU error e and covariance P to its run's sums (consistency_statistics.h). The pooled
// mean NEES, the per-axis ratio RMS(e)/RMS(σ) and the fraction beyond 3σ come with 95 % intervals
// by the cluster bootstrap over seeds (a run is about one draw of the slow errors).
//
// Writes DIR/consistency.json (figures, intervals, checks, per-seed table, histograms),
// DIR/consistency.md, and DIR/consistency.png through tools/plot_consistency.py when Debian's
// python3 with matplotlib is there. A progress line per seed on stderr.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_registry.h"
#include "consistency_statistics.h"
#include "integrity_validation.h"

namespace {

namespace fs = std::filesystem;
namespace val = imgiv::tools::validation;
namespace cs = imgiv::tools::consistency;
using nlohmann::json;

struct Opts {
  std::string out = "out/consistency";
  std::string seeds = "1:11";
  double duration = 300.0;
  std::string faults = "none";
  std::vector<double> outage;  // START END [s from the start]
  double after_outage_s = 30.0;
  int jobs = 1;
  bool integrity = true;
  bool keep_datasets = false;
  int resamples = 2000;
  // The checks (the defaults are the targets of a consistent estimator).
  std::vector<double> nees_band{2.5, 3.5};
  std::vector<double> ratio_band{0.8, 1.2};
  double max_beyond3 = 0.01;
  std::string plot_script;
};

struct SeedRun {
  std::uint64_t seed = 0;
  cs::RunSums all;          // every epoch of the run
  cs::RunSums outage;       // the outage and the after_outage_s after it (with --gnss-outage)
  double h_mean = NAN, spp_h_mean = NAN, h_mean_where_spp = NAN;
  int h_epochs = 0, spp_epochs = 0;
  long long no_estimate = 0;  // initialized epochs without an estimate (failed)
  double wall_s = 0;
};

json intervalJson(const cs::Interval& i) { return json::array({i.lo, i.hi}); }

json figuresJson(const std::vector<cs::RunSums>& runs, int resamples) {
  cs::RunSums pooled;
  for (const cs::RunSums& r : runs) pooled.merge(r);
  const cs::Figures f = cs::figuresOf(pooled);
  const cs::FigureIntervals iv = cs::bootstrapIntervals(runs, resamples);
  json j;
  j["epochs"] = pooled.epochs;
  j["runs"] = runs.size();
  j["rejected_covariances"] = pooled.rejected;
  j["nees_mean"] = f.nees_mean;
  j["nees_mean_95"] = intervalJson(iv.nees_mean);
  j["nees_max"] = pooled.nees_max;
  const char* axes[3] = {"e", "n", "u"};
  for (int a = 0; a < 3; ++a) {
    j["ratio"][axes[a]] = f.ratio[a];
    j["ratio_95"][axes[a]] = intervalJson(iv.ratio[a]);
    j["beyond_3sigma"][axes[a]] = f.beyond3[a];
    j["beyond_3sigma_95"][axes[a]] = intervalJson(iv.beyond3[a]);
  }
  auto hist = [](const cs::Histogram& h) {
    return json{{"lo", h.lo}, {"hi", h.hi}, {"counts", h.counts}, {"below", h.below}, {"above", h.above}};
  };
  j["histograms"]["nees"] = hist(pooled.nees_hist);
  for (int a = 0; a < 3; ++a) j["histograms"]["normalized_error"][axes[a]] = hist(pooled.normalized[a]);
  return j;
}

// The checks of one set of figures against the bands of the options.
json checksJson(const json& fig, const Opts& o) {
  json c = json::array();
  auto add = [&](const std::string& what, double value, double lo, double hi) {
    c.push_back({{"what", what}, {"value", value}, {"band", json::array({lo, hi})},
                 {"pass", std::isfinite(value) && value >= lo && value <= hi}});
  };
  add("pooled mean NEES", fig["nees_mean"].get<double>(), o.nees_band[0], o.nees_band[1]);
  for (const char* a : {"e", "n", "u"}) {
    add(std::string("RMS(error)/RMS(sigma) ") + a, fig["ratio"][a].get<double>(), o.ratio_band[0], o.ratio_band[1]);
    add(std::string("fraction beyond 3 sigma ") + a, fig["beyond_3sigma"][a].get<double>(), 0.0, o.max_beyond3);
  }
  return c;
}

std::string num(double x, int digits = 3) {
  if (!std::isfinite(x)) return "–";
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

std::string pct(double x) { return std::isfinite(x) ? num(100.0 * x, 3) + " %" : "–"; }

std::string withInterval(const json& v, const json& iv, bool percent = false) {
  auto f = [&](const json& x) { return percent ? pct(x.get<double>()) : num(x.get<double>()); };
  if (!std::isfinite(iv[0].get<double>())) return f(v);
  return f(v) + " [" + f(iv[0]) + ", " + f(iv[1]) + "]";
}

void writeFiguresMd(std::ostream& md, const std::string& title, const json& fig, const json& checks) {
  md << "### " << title << "\n\n" << fig["epochs"] << " epochs of " << fig["runs"]
     << " runs; 95 % intervals over runs (cluster bootstrap).\n\n";
  md << "| figure | value [95 %] | E | N | U |\n|---|---|---|---|---|\n";
  md << "| mean NEES (χ²(3): 3) | " << withInterval(fig["nees_mean"], fig["nees_mean_95"]) << " | | | |\n";
  md << "| RMS(error)/RMS(σ) | | ";
  for (const char* a : {"e", "n", "u"}) md << withInterval(fig["ratio"][a], fig["ratio_95"][a]) << " | ";
  md << "\n| beyond 3σ (Gaussian: 0.27 %) | | ";
  for (const char* a : {"e", "n", "u"}) md << withInterval(fig["beyond_3sigma"][a], fig["beyond_3sigma_95"][a], true) << " | ";
  md << "\n\nChecks: ";
  bool first = true;
  for (const json& c : checks) {
    md << (first ? "" : "; ") << c["what"].get<std::string>() << " " << (c["pass"].get<bool>() ? "pass" : "**fail**");
    first = false;
  }
  md << ".\n\n";
}

void runSeed(const Opts& o, const fs::path& out, SeedRun& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path data = out / "datasets" / ("seed-" + std::to_string(r.seed));
  val::simulateIfMissing(data, o.faults, r.seed, o.duration);
  imgiv::app::RunOptions ro = val::integrityRun(data.string(), (out / "runs" / ("seed-" + std::to_string(r.seed))).string(),
                                                      o.duration, true, 1e3);
  ro.estimator.integrity.enabled = o.integrity;
  ro.estimator.integrity.paper_peb_alongside = false;
  const bool has_outage = o.outage.size() == 2;
  if (has_outage) {
    ro.outage_start_s = o.outage[0];
    ro.outage_end_s = o.outage[1];
  }
  double t_first = NAN;
  ro.imu_filter = [&](imgiv::factors::ImuSample& s) {
    if (std::isnan(t_first)) t_first = s.t_s;
    return true;
  };
  ro.on_epoch = [&](const imgiv::estimator::EpochResult& e, const Eigen::Vector3d* truth) {
    using imgiv::estimator::EpochStatus;
    if (e.status == EpochStatus::kNotInitialized || truth == nullptr) return;
    // Before the yaw is aligned the SPP answers (app/src/yaw_unobservable_solution.h): not the smoother.
    if (imgiv::app::answeredBeforeYawAlignment(e)) return;
    const bool solved = e.status == EpochStatus::kOk || e.status == EpochStatus::kDegraded;
    if (!solved || !e.has_position) { ++r.no_estimate; return; }
    const Eigen::Vector3d err = e.position_enu - *truth;
    r.all.add(err, e.covariance_enu);
    const double t = e.t_s - t_first;
    if (has_outage && t >= o.outage[0] && t < o.outage[1] + o.after_outage_s) r.outage.add(err, e.covariance_enu);
  };
  const imgiv::app::RunSummary s = imgiv::app::runDataset(ro);
  if (!o.keep_datasets) fs::remove_all(data);
  r.h_mean = s.smoother.h_mean;
  r.h_epochs = s.smoother.epochs;
  r.spp_h_mean = s.spp.h_mean;
  r.h_mean_where_spp = s.smoother_where_spp.h_mean;
  r.spp_epochs = s.spp.epochs;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

json perSeedJson(const SeedRun& r) {
  const cs::Figures f = cs::figuresOf(r.all);
  return {{"seed", r.seed},          {"epochs", r.all.epochs},      {"nees_mean", f.nees_mean},
          {"nees_max", r.all.nees_max}, {"ratio", f.ratio},         {"beyond_3sigma", f.beyond3},
          {"h_mean_m", r.h_mean},    {"h_mean_where_spp_m", r.h_mean_where_spp},
          {"spp_h_mean_m", r.spp_h_mean}, {"no_estimate", r.no_estimate},
          {"wall_time_s", r.wall_s}};
}

// Epoch-weighted mean horizontal errors over the runs: the smoother's over all its epochs, and
// the smoother's and SPP's over the epochs where SPP has a fix.
struct MeanHorizontal {
  double smoother = NAN, smoother_where_spp = NAN, spp = NAN;
};

MeanHorizontal meanHorizontal(const std::vector<SeedRun>& runs) {
  double h = 0, hs = 0, spp = 0;
  long long nh = 0, ns = 0;
  for (const SeedRun& r : runs) {
    if (r.h_epochs) { h += r.h_mean * r.h_epochs; nh += r.h_epochs; }
    if (r.spp_epochs) {
      spp += r.spp_h_mean * r.spp_epochs;
      hs += r.h_mean_where_spp * r.spp_epochs;
      ns += r.spp_epochs;
    }
  }
  const double n_h = static_cast<double>(nh), n_s = static_cast<double>(ns);
  return {nh ? h / n_h : NAN, ns ? hs / n_s : NAN, ns ? spp / n_s : NAN};
}

void writeMarkdown(const fs::path& path, const Opts& o, const json& j, const std::vector<SeedRun>& runs) {
  std::ofstream md(path);
  md << "## Estimator consistency: seeds " << o.seeds << ", " << num(o.duration, 5) << " s, faults " << o.faults;
  if (o.outage.size() == 2) md << ", GNSS outage " << num(o.outage[0], 5) << "–" << num(o.outage[1], 5) << " s";
  md << (o.integrity ? ", integrity on" : ", integrity off") << "\n\n";
  writeFiguresMd(md, "All epochs", j["all"], j["checks"]);
  if (j.contains("outage"))
    writeFiguresMd(md, "The outage and the " + num(o.after_outage_s) + " s after it", j["outage"], j["outage_checks"]);
  md << "Mean horizontal error: smoother " << num(j["h_mean_m"].get<double>()) << " m over all its epochs; "
     << num(j["h_mean_where_spp_m"].get<double>()) << " m against imgiv SPP's " << num(j["spp_h_mean_m"].get<double>())
     << " m over the epochs where SPP has a fix (the paper's Table I: 0.64–0.67 m).\n\n";
  md << "| seed | epochs | mean NEES | max NEES | ratio E | N | U | beyond 3σ E | N | U | H mean [m] | SPP H mean [m] |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SeedRun& r : runs) {
    const cs::Figures f = cs::figuresOf(r.all);
    md << "| " << r.seed << " | " << r.all.epochs << " | " << num(f.nees_mean) << " | " << num(r.all.nees_max) << " | "
       << num(f.ratio[0]) << " | " << num(f.ratio[1]) << " | " << num(f.ratio[2]) << " | " << pct(f.beyond3[0]) << " | "
       << pct(f.beyond3[1]) << " | " << pct(f.beyond3[2]) << " | " << num(r.h_mean) << " | " << num(r.spp_h_mean) << " |\n";
  }
}

// The plot script beside the binary's source, or the one given; silent when python3 lacks matplotlib.
void plot(const Opts& o, const fs::path& out) {
  std::string script = o.plot_script;
  if (script.empty()) {
    for (const fs::path& p : {fs::path(IMGIV_TOOLS_DIR) / "plot_consistency.py", fs::path(IMGIV_SHARE_DIR) / "plot_consistency.py"})
      if (fs::exists(p)) { script = p.string(); break; }
  }
  if (script.empty() || !fs::exists("/usr/bin/python3")) {
    std::cerr << "consistency: no plot (tools/plot_consistency.py or /usr/bin/python3 not found)\n";
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + (out / "consistency.json").string() + "' --out '" +
                          (out / "consistency.png").string() + "'";
  if (std::system(cmd.c_str()) != 0) std::cerr << "consistency: the plot failed (" << cmd << ")\n";
}

int run(const Opts& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const auto [a, b] = val::parseSeedRange(o.seeds);
  if (!o.outage.empty() && (o.outage.size() != 2 || !(o.outage[1] > o.outage[0])))
    throw std::invalid_argument("--gnss-outage: expected START END with END > START");
  if (o.nees_band.size() != 2 || o.ratio_band.size() != 2)
    throw std::invalid_argument("--nees-band and --ratio-band take LO HI");
  const fs::path out(o.out);
  fs::create_directories(out);
  std::vector<SeedRun> runs;
  for (std::uint64_t s = a; s < b; ++s) {
    runs.emplace_back();
    runs.back().seed = s;
  }
  std::cerr << "imgiv consistency: seeds " << a << ".." << b - 1 << ", " << o.duration << " s, faults " << o.faults
            << ", " << o.jobs << " jobs\n";
  std::mutex log_m;
  std::size_t done = 0;
  val::runParallel(runs.size(), o.jobs, [&](std::size_t i) {
    runSeed(o, out, runs[i]);
    const cs::Figures f = cs::figuresOf(runs[i].all);
    std::lock_guard<std::mutex> lock(log_m);
    std::cerr << "[" << ++done << "/" << runs.size() << ", "
              << std::lround(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count())
              << " s] seed " << runs[i].seed << ": " << runs[i].all.epochs << " epochs, mean NEES " << num(f.nees_mean)
              << ", ratio E/N/U " << num(f.ratio[0]) << " / " << num(f.ratio[1]) << " / " << num(f.ratio[2]) << ", "
              << num(runs[i].wall_s) << " s" << std::endl;
  });
  json j;
  j["config"] = {{"seeds", o.seeds},           {"duration_s", o.duration}, {"faults", o.faults},
                 {"gnss_outage_s", o.outage},  {"after_outage_s", o.after_outage_s},
                 {"integrity", o.integrity},   {"bootstrap_resamples", o.resamples}};
  std::vector<cs::RunSums> all, outage;
  for (const SeedRun& r : runs) {
    all.push_back(r.all);
    outage.push_back(r.outage);
  }
  j["all"] = figuresJson(all, o.resamples);
  j["checks"] = checksJson(j["all"], o);
  if (o.outage.size() == 2) {
    j["outage"] = figuresJson(outage, o.resamples);
    j["outage_checks"] = checksJson(j["outage"], o);
  }
  const MeanHorizontal mh = meanHorizontal(runs);
  j["h_mean_m"] = mh.smoother;
  j["h_mean_where_spp_m"] = mh.smoother_where_spp;
  j["spp_h_mean_m"] = mh.spp;
  for (const SeedRun& r : runs) j["per_seed"].push_back(perSeedJson(r));
  std::ofstream(out / "consistency.json") << j.dump(1) << "\n";
  writeMarkdown(out / "consistency.md", o, j, runs);
  plot(o, out);
  std::cout << std::ifstream(out / "consistency.md").rdbuf();
  std::cerr << "wrote " << (out / "consistency.json").string() << " and consistency.md in "
            << num(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), 4) << " s\n";
  return 0;
}

imgiv::tools::CommandRun setup(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--out", o->out, "output folder (consistency.json, consistency.md, consistency.png, runs/)")
      ->capture_default_str();
  app.add_option("--seeds", o->seeds, "A:B, the seeds A, A+1, ..., B-1")->capture_default_str();
  app.add_option("--duration", o->duration, "seconds of each run")->capture_default_str()->check(CLI::Range(30.0, 1500.0));
  app.add_option("--faults", o->faults, "none, a mode of the simulator or a faults YAML file")->capture_default_str();
  app.add_option("--gnss-outage", o->outage, "START END: every GNSS measurement in [START, END) s removed")
      ->expected(2);
  app.add_option("--after-outage", o->after_outage_s, "seconds after the outage counted with it")->capture_default_str();
  app.add_option("--jobs", o->jobs, "runs in parallel (threads)")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_flag("!--no-integrity", o->integrity, "run without the integrity monitor (its FDE can change the estimate)");
  app.add_flag("--keep-datasets", o->keep_datasets, "keep the simulated datasets");
  app.add_option("--bootstrap", o->resamples, "bootstrap resamples of the seeds")->capture_default_str()
      ->check(CLI::Range(100, 100000));
  app.add_option("--nees-band", o->nees_band, "LO HI of the pooled mean NEES check")->expected(2)->capture_default_str();
  app.add_option("--ratio-band", o->ratio_band, "LO HI of the per-axis RMS(error)/RMS(sigma) check")->expected(2)
      ->capture_default_str();
  app.add_option("--max-beyond-3sigma", o->max_beyond3, "largest pooled fraction beyond 3 sigma per axis")
      ->capture_default_str();
  app.add_option("--plot-script", o->plot_script, "plot_consistency.py to draw consistency.png with");
  return [o] { return run(*o); };
}

const imgiv::tools::CommandRegistration kConsistency{
    "consistency", "Estimator consistency over an ensemble of seeds (NEES, error/sigma, beyond 3 sigma)", setup};

}  // namespace
