// The estimator's steady-state epoch (the target of benchmarks/README.md: "steady-state epoch
// in the estimator ≤ 2 ms p50 on 1 thread for the reference window, with its p99").
//
// Drives the real estimator::Estimator over the sports-field simulation (sim/, seed 1, no
// fault, 60 s by default: `imgiv simulate --scenario sports-field --faults none --seed 1
// --duration 60` in memory), fed as a host does (examples/embed_estimator.cpp): every IMU
// sample, every camera frame lifted to the unit plane, and every GNSS epoch as corrected
// SatelliteMeasurements (GnssMeasurementBuilder at an SPP fix, with the simulator's GNSS noise
// as dataset_runner reads it from config.yaml). The SPP fixes and the measurements are built
// once, before anything is timed: only the estimator's calls are in the timings.
//
// Timed: every addGnss call (it returns the epoch result), wall clock and process CPU time,
// after the window is full (the first marginalization done: the steady state), split into
// keyframe epochs (window solve, marginalization, covariance, integrity when on) and the
// epochs between keyframes (IMU prediction). addImu/addFeatures are timed in total only.
// Reported beside the timings: how often a keyframe's window has the block shape of an earlier
// one (where a reused symbolic analysis could apply), the integrity detections and exclusions
// of the fault-free stream (false alarms, each exclusion a re-solve) and the degraded epochs' reasons.
// Each Google Benchmark iteration is one pass over the whole stream with a fresh Estimator;
// the percentiles pool the epochs of all passes. Three configurations: integrity off and on
// as run for Table I (GNSS error states on), and integrity off with the GNSS error states off,
// the shape of the reference window the target names.
//
// Options: --markdown=FILE appends the tables to FILE; --duration=S (60); --passes=N (3).
// Threads: the estimator runs on the caller's thread; CHOLMOD's only threading is OpenMP
// (supernodal BLAS, not used by the simplicial LDLᵀ of core/), set from outside with
// OMP_NUM_THREADS / OPENBLAS_NUM_THREADS (scripts/bench runs 1 and 2); the values are printed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <cholmod.h>

#include "bench_report.h"
#include "estimator_stream.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/estimator/estimator.h"
#include "separation_cost.h"

using namespace imgiv;
using bench::GnssInput;
using bench::Stream;

namespace {

struct Sample {
  double wall = 0.0, cpu = 0.0;  // seconds
};

struct WindowShape {
  int unknowns = 0, rows = 0, factors = 0, keyframes = 0, landmarks = 0;
  std::map<char, int> dims;  // unknowns by key symbol
  // What CholmodFactorization::prepare() compares to reuse a symbolic analysis: the blocks'
  // dimensions, then the block adjacency's column pointers and row indices.
  std::vector<int> block_shape;
};

// The factorization of one steady keyframe's window (at the estimate the estimator returned):
// core's CholmodFactorization (block CAMD, simplicial LDLᵀ) against CHOLMOD's own scalar AMD,
// simplicial and supernodal, on the same H. Times are CPU medians of repeated calls.
struct FactorizationDiagnostics {
  bool done = false;
  long nnz_h = 0, nnz_l_core = 0, nnz_l_amd = 0;
  long nnz_l_constrained = 0;
  double analyze_constrained = 0;
  double analyze_core = 0, factorize_core = 0, analyze_amd = 0, factorize_amd_simplicial = 0,
         factorize_amd_supernodal = 0, linearize = 0, build = 0;
};

template <class F>
double cpuMedian(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const double c0 = bench::cpuSeconds();
    f();
    t.push_back(bench::cpuSeconds() - c0);
  }
  return bench::median(t);
}

FactorizationDiagnostics diagnose(const estimator::Estimator& est) {
  FactorizationDiagnostics d;
  const int reps = 15;
  d.build = cpuMedian(reps, [&] { SparseLinearSystem s(est.graph(), est.values()); benchmark::DoNotOptimize(s); });
  SparseLinearSystem sys(est.graph(), est.values());
  d.linearize = cpuMedian(reps, [&] {
    sys.forgetLinearizations();  // a full linearization, not the kept ones of the last rep
    sys.linearize(est.values());
  });
  d.nnz_h = static_cast<long>(sys.rowIndices().size());
  CholmodFactorization f;
  d.analyze_core = cpuMedian(reps, [&] { f.analyze(sys); });
  // Alternating with slightly damped values: each call factorizes (the same values twice in a
  // row are not factorized again).
  std::vector<double> damped = sys.hessianValues();
  for (int j = 0; j < sys.dimension(); ++j) damped[sys.diagonalPositions()[j]] *= 1.0 + 1e-9;
  int call = 0;
  d.factorize_core = cpuMedian(reps, [&] { f.factorize(sys, (++call % 2) ? damped : sys.hessianValues()); });
  d.nnz_l_core = f.factorNonZeros();
  // The estimator's ordering: the newest keyframe's P Q V and the yaw last (optimizerParams()).
  std::uint64_t newest = 0;
  for (Key k : sys.keys())
    if (symbolChr(k) == 'p') newest = std::max(newest, symbolIndex(k));
  OrderingConstraints last;
  for (char c : {'p', 'q', 'v'}) last.groups[Symbol(c, newest)] = 1;
  last.groups[Symbol('y', 0)] = 1;
  CholmodFactorization fc;
  d.analyze_constrained = cpuMedian(reps, [&] { fc.analyze(sys, last); });
  fc.factorize(sys);
  d.nnz_l_constrained = fc.factorNonZeros();
  for (const int mode : {CHOLMOD_SIMPLICIAL, CHOLMOD_SUPERNODAL}) {
    cholmod_common c;
    cholmod_start(&c);
    c.supernodal = mode;
    c.final_ll = mode == CHOLMOD_SUPERNODAL ? 1 : 0;
    cholmod_sparse A{};
    A.nrow = A.ncol = static_cast<size_t>(sys.dimension());
    A.nzmax = sys.rowIndices().size();
    A.p = const_cast<int*>(sys.columnPointers().data());
    A.i = const_cast<int*>(sys.rowIndices().data());
    A.x = const_cast<double*>(sys.hessianValues().data());
    A.stype = 1;
    A.itype = CHOLMOD_INT;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = A.packed = 1;
    cholmod_factor* L = nullptr;
    const double an = cpuMedian(reps, [&] {
      if (L) cholmod_free_factor(&L, &c);
      L = cholmod_analyze(&A, &c);
    });
    const double fa = cpuMedian(reps, [&] { cholmod_factorize(&A, L, &c); });
    if (mode == CHOLMOD_SIMPLICIAL) {
      d.analyze_amd = an;
      d.factorize_amd_simplicial = fa;
      d.nnz_l_amd = static_cast<long>(c.lnz);
    } else {
      d.factorize_amd_supernodal = fa;
    }
    cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
  }
  d.done = true;
  return d;
}

FactorizationDiagnostics g_diag;
bench::SeparationCost g_separation;  // at the 40th steady keyframe of the first integrity-on pass

struct Collected {
  std::vector<Sample> all, keyframe, between, filling;
  std::vector<int> iterations;
  std::vector<double> unknowns, rows, factors, gnss_error_unknowns, landmark_unknowns;
  WindowShape shape_median_kf;  // the window at one steady keyframe (the middle one of a pass)
  double feed_wall = 0.0, feed_cpu = 0.0;  // addImu + addFeatures, all passes
  int passes = 0, failed = 0, degraded = 0;
  double total_cpu = 0.0;
  // Steady keyframes whose window has the block shape of the previous keyframe's, or of any
  // earlier keyframe's in the pass: where a cache of symbolic analyses could hit.
  int shape_as_previous = 0, shape_seen_before = 0;
  // Steady keyframes where integrity detected a fault (a fault-free stream: false alarms) and
  // the exclusions made (each one re-solves the window); why the degraded epochs were.
  int detections = 0;
  std::map<std::string, int> exclusions;  // by sensor block ("gnss", "imu", "vision")
  std::map<std::string, int> degraded_reasons;
};

std::map<std::string, Collected> g_collected;
Stream* g_stream = nullptr;

WindowShape shapeOf(const estimator::Estimator& est) {
  WindowShape w;
  const SparseLinearSystem sys(est.graph(), est.values());
  w.unknowns = sys.dimension();
  w.rows = sys.rows();
  w.factors = static_cast<int>(sys.factorHandles().size());
  w.keyframes = est.keyframesInWindow();
  w.landmarks = est.landmarksInWindow();
  for (int b = 0; b < sys.numBlocks(); ++b) w.dims[symbolChr(sys.keys()[b])] += sys.blockDim(b);
  for (int b = 0; b < sys.numBlocks(); ++b) w.block_shape.push_back(sys.blockDim(b));
  w.block_shape.insert(w.block_shape.end(), sys.neighborPointers().begin(), sys.neighborPointers().end());
  w.block_shape.insert(w.block_shape.end(), sys.neighborIndices().begin(), sys.neighborIndices().end());
  return w;
}

// The row of the reference window's shape (the target's: 10 keyframes × 20 states + yaw, the
// inverse depths, the pseudoranges; 351 unknowns there): the same estimator and stream with
// the GNSS error states off. As run for Table I they add ~456 unknowns (a multipath state per
// satellite and keyframe, the atmosphere states).
constexpr const char* kReferenceShape = "integrity off, GNSS error states off (reference shape)";

void runPass(const Stream& s, bool integrity, bool error_states, Collected& out) {
  estimator::EstimatorOptions eo = s.options;
  eo.integrity.enabled = integrity;
  eo.gnss_error_states = error_states;
  estimator::Estimator est(eo);
  std::size_t imu_i = 0, frame_i = 0;
  std::vector<WindowShape> shapes;
  std::set<std::vector<int>> seen_shapes;
  for (const GnssInput& g : s.gnss) {
    const auto f0 = std::chrono::steady_clock::now();
    const double fc0 = bench::cpuSeconds();
    for (; imu_i < g.imu_end; ++imu_i) est.addImu(s.imu[imu_i]);
    for (; frame_i < g.frame_end; ++frame_i) est.addFeatures(s.frames[frame_i].first, s.frames[frame_i].second);
    out.feed_cpu += bench::cpuSeconds() - fc0;
    out.feed_wall += bench::seconds(f0, std::chrono::steady_clock::now());
    const bool was_initialized = est.initialized();
    const bool steady = was_initialized && est.marginalizations() > 0;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = bench::cpuSeconds();
    const std::optional<estimator::EpochResult> r = est.addGnss(g.t, g.meas);
    const double cpu = bench::cpuSeconds() - c0;
    const double wall = bench::seconds(t0, std::chrono::steady_clock::now());
    out.total_cpu += cpu;
    if (!was_initialized || !r) continue;  // before and at the initialization
    const Sample sm{wall, cpu};
    if (!steady) {
      out.filling.push_back(sm);
      continue;
    }
    if (r->status == estimator::EpochStatus::kFailed) ++out.failed;
    if (r->status == estimator::EpochStatus::kDegraded) {
      ++out.degraded;
      ++out.degraded_reasons[r->reason];
    }
    out.detections += r->integrity.fault_detected ? 1 : 0;
    for (const std::string& what : r->integrity.excluded) ++out.exclusions[what.substr(0, what.find(':'))];
    out.all.push_back(sm);
    if (r->keyframe) {
      out.keyframe.push_back(sm);
      out.iterations.push_back(r->iterations);
      WindowShape w = shapeOf(est);  // outside the timed call
      out.unknowns.push_back(w.unknowns);
      out.rows.push_back(w.rows);
      out.factors.push_back(w.factors);
      int gnss_err = 0;
      for (const auto& [c, d] : w.dims)
        if (std::string("pqvbcdyl").find(c) == std::string::npos) gnss_err += d;
      out.gnss_error_unknowns.push_back(gnss_err);
      out.landmark_unknowns.push_back(w.dims.count('l') ? w.dims.at('l') : 0);
      if (!shapes.empty() && shapes.back().block_shape == w.block_shape) ++out.shape_as_previous;
      if (!seen_shapes.insert(w.block_shape).second) ++out.shape_seen_before;
      shapes.push_back(std::move(w));
      if (!g_diag.done && !integrity && error_states && out.keyframe.size() == 40) g_diag = diagnose(est);
      if (!g_separation.done && integrity && error_states && out.keyframe.size() == 40)
        g_separation = bench::separationCost(est, eo.integrity.window_epochs);
    } else {
      out.between.push_back(sm);
    }
  }
  if (!shapes.empty()) out.shape_median_kf = shapes[shapes.size() / 2];
  ++out.passes;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  // Nearest rank.
  const std::size_t k = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(k, 1, v.size()) - 1];
}

std::vector<double> field(const std::vector<Sample>& s, bool cpu) {
  std::vector<double> v;
  v.reserve(s.size());
  for (const Sample& x : s) v.push_back(cpu ? x.cpu : x.wall);
  return v;
}

void BM_EstimatorEpoch(benchmark::State& state, bool integrity, bool error_states) {
  const std::string name = !error_states ? kReferenceShape : integrity ? "integrity on" : "integrity off";
  Collected& c = g_collected[name];
  for (auto _ : state) {
    const double before = c.total_cpu;
    const auto t0 = std::chrono::steady_clock::now();
    runPass(*g_stream, integrity, error_states, c);
    state.SetIterationTime(bench::seconds(t0, std::chrono::steady_clock::now()));
    benchmark::DoNotOptimize(before);
  }
  state.counters["kf_p50_ms"] = percentile(field(c.keyframe, true), 50) * 1e3;
  state.counters["kf_p99_ms"] = percentile(field(c.keyframe, true), 99) * 1e3;
  state.counters["all_p50_ms"] = percentile(field(c.all, true), 50) * 1e3;
  state.counters["all_p99_ms"] = percentile(field(c.all, true), 99) * 1e3;
}

std::string fmt(double v, int prec = 3) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(prec) << v;
  return o.str();
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "unset";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  const std::string markdown = bench::takeOption(args, "markdown");
  const std::string duration = bench::takeOption(args, "duration");
  const std::string passes = bench::takeOption(args, "passes");
  const double duration_s = duration.empty() ? 60.0 : std::atof(duration.c_str());
  const int n_passes = passes.empty() ? 3 : std::max(1, std::atoi(passes.c_str()));
  int ac = static_cast<int>(args.size());
  benchmark::Initialize(&ac, args.data());

  std::fprintf(stderr, "simulating the sports field, %.0f s, seed 1, no fault...\n", duration_s);
  Stream stream = bench::makeStream(duration_s);
  g_stream = &stream;
  const std::pair<const char*, std::pair<bool, bool>> configs[] = {
      {"BM_EstimatorEpoch/integrity:0", {false, true}},
      {"BM_EstimatorEpoch/integrity:1", {true, true}},
      {"BM_EstimatorEpoch/integrity:0/error_states:0", {false, false}}};
  for (const auto& [bm_name, config] : configs) {
    const auto [integrity, error_states] = config;
    benchmark::RegisterBenchmark(bm_name, [integrity, error_states](benchmark::State& st) {
      BM_EstimatorEpoch(st, integrity, error_states);
    })
        ->Iterations(1)
        ->Repetitions(n_passes)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();

  const std::string threads = "OMP_NUM_THREADS=" + env("OMP_NUM_THREADS") +
                              ", OPENBLAS_NUM_THREADS=" + env("OPENBLAS_NUM_THREADS");
  std::ostringstream md;
  md << "\n### Estimator epoch, steady state, " << threads << " (benchmarks/estimator/estimator_epoch_benchmark.cpp)\n\n";
  md << "The real `estimator::Estimator` over the sports-field simulation (seed 1, no fault, " << fmt(duration_s, 0)
     << " s, camera on), " << n_passes << " passes pooled; every `addGnss` call timed after the window is full "
     << "(first marginalization). The estimator runs on 1 thread; " << threads << ".\n\n";
  for (const auto& [name, c] : g_collected) {
    if (c.keyframe.empty()) continue;
    const WindowShape& w = c.shape_median_kf;
    md << "Window (" << name << ", median over the steady keyframes): " << fmt(bench::median(c.unknowns), 0)
       << " unknowns (range " << fmt(*std::min_element(c.unknowns.begin(), c.unknowns.end()), 0) << "–"
       << fmt(*std::max_element(c.unknowns.begin(), c.unknowns.end()), 0) << "), " << fmt(bench::median(c.rows), 0)
       << " rows, " << fmt(bench::median(c.factors), 0) << " factors; GNSS error states "
       << fmt(bench::median(c.gnss_error_unknowns), 0) << " unknowns, inverse depths "
       << fmt(bench::median(c.landmark_unknowns), 0) << "; LM iterations per keyframe median "
       << fmt(bench::median(std::vector<double>(c.iterations.begin(), c.iterations.end())), 0)
       << ". One keyframe's window: " << w.keyframes << " keyframes, unknowns by key symbol";
    for (const auto& [ch, d] : w.dims) md << " " << ch << ":" << d;
    md << " (" << w.unknowns << " unknowns, " << w.rows << " rows, " << w.factors << " factors).\n\n";
  }
  md << "| integrity | epochs | count | CPU p50 [ms] | CPU p99 [ms] | wall p50 [ms] | wall p99 [ms] | CPU max [ms] |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, c] : g_collected) {
    const std::pair<const char*, const std::vector<Sample>*> rows[] = {
        {"all output epochs", &c.all}, {"keyframe epochs", &c.keyframe}, {"non-keyframe epochs", &c.between},
        {"window filling (before the first marginalization)", &c.filling}};
    for (const auto& [what, v] : rows) {
      const std::vector<double> cpu = field(*v, true), wall = field(*v, false);
      md << "| " << name << " | " << what << " | " << v->size() << " | " << fmt(percentile(cpu, 50) * 1e3) << " | "
         << fmt(percentile(cpu, 99) * 1e3) << " | " << fmt(percentile(wall, 50) * 1e3) << " | "
         << fmt(percentile(wall, 99) * 1e3) << " | "
         << fmt((cpu.empty() ? 0.0 : *std::max_element(cpu.begin(), cpu.end())) * 1e3) << " |\n";
    }
  }
  md << "\n";
  for (const auto& [name, c] : g_collected) {
    md << "* " << name << ": " << c.failed << " failed and " << c.degraded << " degraded steady epochs; addImu + addFeatures "
       << fmt(c.feed_cpu / std::max(1, c.passes) * 1e3, 1) << " ms CPU per pass in total; window block shape "
       << "(the symbolic analysis' key) as at the previous keyframe " << c.shape_as_previous << " times, as at any "
       << "earlier keyframe of the pass " << c.shape_seen_before << " times, of " << c.keyframe.size()
       << " steady keyframes; integrity detections " << c.detections << ", exclusions";
    if (c.exclusions.empty()) md << " none";
    for (const auto& [block, count] : c.exclusions) md << " " << block << ":" << count;
    for (const auto& [reason, count] : c.degraded_reasons) md << "; degraded " << count << "×: " << reason;
    md << ".\n";
  }
  if (g_diag.done) {
    const FactorizationDiagnostics& d = g_diag;
    md << "\nOne steady keyframe's window (the 40th, integrity off), CPU medians of 15 calls: SparseLinearSystem build "
       << fmt(d.build * 1e3) << " ms, linearize " << fmt(d.linearize * 1e3) << " ms; nnz(H upper) " << d.nnz_h
       << "; core's CholmodFactorization (block CAMD, simplicial LDLᵀ): analysis " << fmt(d.analyze_core * 1e3)
       << " ms, numeric factorization " << fmt(d.factorize_core * 1e3) << " ms, nnz(L) " << d.nnz_l_core
       << "; with the estimator's ordering constraint (newest P Q V and the yaw last): analysis "
       << fmt(d.analyze_constrained * 1e3) << " ms, nnz(L) " << d.nnz_l_constrained
       << "; CHOLMOD's scalar AMD on the same H: analysis " << fmt(d.analyze_amd * 1e3) << " ms, nnz(L) "
       << d.nnz_l_amd << ", simplicial factorization " << fmt(d.factorize_amd_simplicial * 1e3)
       << " ms, supernodal " << fmt(d.factorize_amd_supernodal * 1e3) << " ms.\n";
  }
  if (g_separation.done) {
    const bench::SeparationCost& c = g_separation;
    md << "\nSolution separation on one steady keyframe's window (the 40th, integrity on; "
       << "benchmarks/estimator/separation_cost.h): " << c.unknowns << " unknowns, " << c.rows << " rows, "
       << c.satellites << " satellites, " << c.modes << " sub-solutions (G, GI, GV, GIV per satellite; I, V, IV), "
       << "CPU medians of 5 rounds: all of them by `subSolutions` (a reduced factorization per common block, a "
       << "Woodbury downdate per satellite) " << fmt(c.shared_s * 1e3, 1) << " ms, against a re-solve "
       << "(`kRefactorize`: assembly, factorization and solve of the other rows' information) per mode "
       << fmt(c.resolve_s * 1e3, 1) << " ms: ratio " << fmt(c.resolve_s / c.shared_s, 1)
       << "; largest difference of the separations " << c.max_difference_m << " m.\n";
  }
  // The target is stated for the reference window: its verdict is read on that row; the row
  // as run for Table I (GNSS error states on, twice the unknowns) is given beside it.
  auto p50Of = [](const Collected& c) { return percentile(field(c.keyframe, true), 50) * 1e3; };
  auto p99Of = [](const Collected& c) { return percentile(field(c.keyframe, true), 99) * 1e3; };
  if (g_collected.count(kReferenceShape)) {
    const Collected& c = g_collected.at(kReferenceShape);
    const double p50 = p50Of(c);
    md << "\nTarget (steady-state epoch ≤ 2 ms p50 on 1 thread for the reference window): keyframe epochs of the "
       << "reference shape (GNSS error states off) p50 " << fmt(p50) << " ms CPU, p99 " << fmt(p99Of(c)) << " ms → "
       << (p50 <= 2.0 ? "**met**" : "**missed**") << "; all output epochs p50 "
       << fmt(percentile(field(c.all, true), 50) * 1e3) << " ms (the non-keyframe epochs are IMU predictions).";
    if (g_collected.count("integrity off")) {
      const Collected& on = g_collected.at("integrity off");
      md << " As run for Table I (GNSS error states on, integrity off): keyframe p50 " << fmt(p50Of(on)) << " ms, p99 "
         << fmt(p99Of(on)) << " ms.";
    }
    md << "\n";
  }
  // The keyframe as the estimator runs it for Table I and `imgiv run --integrity`: GNSS error
  // states on, integrity on, the real window (targets of benchmarks/README.md).
  if (g_collected.count("integrity on")) {
    const Collected& c = g_collected.at("integrity on");
    const double p50 = p50Of(c), p99 = p99Of(c);
    md << "\nTarget (estimator keyframe epoch, integrity on, real window (GNSS error states on): p50 ≤ 2 ms, p99 ≤ 5 ms "
       << "on 1 thread): p50 " << fmt(p50) << " ms CPU, p99 " << fmt(p99) << " ms, window " << fmt(bench::median(c.unknowns), 0)
       << " unknowns → " << (p50 <= 2.0 && p99 <= 5.0 ? "**met**" : "**missed**") << ".\n";
  }
  std::cout << md.str();
  if (!markdown.empty()) {
    std::ofstream f(markdown, std::ios::app);
    f << md.str();
  }
  benchmark::Shutdown();
  return 0;
}
