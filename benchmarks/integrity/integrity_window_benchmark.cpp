// imgiv's smoother epoch, stage by stage, on windows built from the sports-field simulation
// (benchmarks/window/reference_window.h; the targets of benchmarks/README.md):
//  * Google Benchmark medians on the reference window (10 keyframes, 150 features, 30
//    satellites): 4 linearizations, 4 × (factorization + solve + retract), the 4-iteration
//    Gauss-Newton solve, marginalization of the oldest keyframe, the integrity quantities
//    (selected inverse, marginals, hat rows, leverages, tests, PEB), and the epoch in total;
//  * scaling: the same stages (medians of interleaved rounds) as keyframes (5–40), features
//    (50–1000) and satellites per epoch (8–60) grow, with the fitted exponent of each stage
//    (time ∝ size^k, log-log least squares).
// Threads: CHOLMOD's simplicial factorization, the Takahashi recursion and the integrity
// algebra are single-threaded at this size, so imgiv runs on 1 thread only (Ceres' 1/2
// thread runs are in benchmarks/ceres/).
// Options: --markdown=FILE appends the tables to FILE; --no-scaling skips the sweeps.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <benchmark/benchmark.h>

#include "fresh_factorization.h"
#include "bench_report.h"
#include "imgiv_stages.h"
#include "reference_window.h"

using namespace imgiv;
using namespace imgiv::bench;

namespace {

struct Reference {
  ReferenceWindow window = buildReferenceWindow();
  ImgivStages stages{window};
  double bounds_hpeb = 0;  // the slope-bounds shortcut's HPEB (∞ when a test row has r ≈ 0)
  Reference() {
    stages.gaussNewton();
    stages.prepareIntegrity();
    bounds_hpeb = stages.integrityWithSlopeBounds();
  }
};
Reference& reference() {
  static Reference r;
  return r;
}

void BM_Linearize4(benchmark::State& state) {
  Reference& r = reference();
  SparseLinearSystem system(r.window.graph, r.window.initial);
  for (auto _ : state)
    for (int i = 0; i < 4; ++i) {
      system.forgetLinearizations();  // each a full linearization, as at the moved values of a GN step
      system.linearize(r.window.initial);
      benchmark::DoNotOptimize(system.hessianValues().data());
    }
}
void BM_FactorizeSolve4(benchmark::State& state) {
  Reference& r = reference();
  SparseLinearSystem system(r.window.graph, r.window.initial);
  system.linearize(r.window.initial);
  CholmodFactorization chol;
  chol.analyze(system, r.window.ordering);
  Eigen::VectorXd x(system.dimension());
  for (auto _ : state)
    for (int i = 0; i < 4; ++i) {
      bench::factorizeAfresh(chol, system);  // the same H four times: each a real factorization
      x = -system.gradient();
      chol.solveInPlace(x);
      benchmark::DoNotOptimize(x.data());
    }
}
void BM_GaussNewton4(benchmark::State& state) {
  ReferenceWindow& w = reference().window;
  ImgivStages stages(w);
  for (auto _ : state) benchmark::DoNotOptimize(stages.gaussNewton());
}
void BM_Marginalize(benchmark::State& state) {
  Reference& r = reference();
  for (auto _ : state) {
    MarginalizationResult m = r.stages.marginalizeOldest();
    benchmark::DoNotOptimize(m.prior.get());
  }
}
void BM_Integrity(benchmark::State& state) {
  Reference& r = reference();
  for (auto _ : state) benchmark::DoNotOptimize(r.stages.integrity());
}
void BM_IntegritySlopeBounds(benchmark::State& state) {
  Reference& r = reference();
  for (auto _ : state) benchmark::DoNotOptimize(r.stages.integrityWithSlopeBounds());
}
void BM_IntegrityWithRelinearization(benchmark::State& state) {
  Reference& r = reference();
  for (auto _ : state) {
    r.stages.prepareIntegrity();
    benchmark::DoNotOptimize(r.stages.integrity());
  }
}
void BM_Epoch(benchmark::State& state) {
  ReferenceWindow& w = reference().window;
  ImgivStages stages(w);
  for (auto _ : state) {
    stages.gaussNewton();
    MarginalizationResult m = stages.marginalizeOldest();
    stages.prepareIntegrity();
    benchmark::DoNotOptimize(stages.integrity());
    benchmark::DoNotOptimize(m.prior.get());
  }
}

BENCHMARK(BM_Linearize4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FactorizeSolve4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GaussNewton4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Marginalize)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Integrity)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntegritySlopeBounds)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntegrityWithRelinearization)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Epoch)->Unit(benchmark::kMicrosecond);

// --- scaling ---
struct StageMedians {
  int unknowns = 0, rows = 0;
  double linearize = 0, factor_solve = 0, solve = 0, marginalize = 0, relinearize = 0, integrity = 0, bounds = 0,
         total = 0;
};

// Process CPU time of each stage, medians over interleaved rounds (the machine is shared).
StageMedians timeWindow(const WindowSpec& spec, double budget_s) {
  const ReferenceWindow w = buildReferenceWindow(spec);
  ImgivStages s(w);
  std::vector<double> lin, fs, gn, marg, relin, integ, bounds, total;
  const double start = cpuSeconds();
  for (int round = 0; round < 201; ++round) {
    ImgivStages::GnTimes t;  // wall-clock split of the GN time, scaled to its CPU time below
    const double t0 = cpuSeconds();
    s.gaussNewton(&t);
    const double t1 = cpuSeconds();
    MarginalizationResult m = s.marginalizeOldest();
    benchmark::DoNotOptimize(m.prior.get());
    const double t2 = cpuSeconds();
    s.prepareIntegrity();
    const double t3 = cpuSeconds();
    benchmark::DoNotOptimize(s.integrity());
    const double t4 = cpuSeconds();
    benchmark::DoNotOptimize(s.integrityWithSlopeBounds());
    const double t5 = cpuSeconds();
    const double split = t.linearize_s + t.factor_solve_s;
    lin.push_back(split > 0 ? (t1 - t0) * t.linearize_s / split : 0.0);
    fs.push_back(split > 0 ? (t1 - t0) * t.factor_solve_s / split : 0.0);
    gn.push_back(t1 - t0);
    marg.push_back(t2 - t1);
    relin.push_back(t3 - t2);
    integ.push_back(t4 - t3);
    bounds.push_back(t5 - t4);
    total.push_back(t4 - t0);
    if (round >= 6 && cpuSeconds() - start > budget_s) break;
  }
  StageMedians r;
  r.unknowns = w.unknowns();
  r.rows = w.rows();
  r.linearize = median(lin);
  r.factor_solve = median(fs);
  r.solve = median(gn);
  r.marginalize = median(marg);
  r.relinearize = median(relin);
  r.integrity = median(integ);
  r.bounds = median(bounds);
  r.total = median(total);
  return r;
}

std::string scalingTables() {
  std::ostringstream out;
  struct Sweep {
    const char* name;
    std::vector<int> sizes;
    WindowSpec (*make)(int);
  };
  const std::vector<Sweep> sweeps = {
      {"keyframes", {5, 10, 20, 40}, [](int n) { WindowSpec s; s.keyframes = n; return s; }},
      {"features", {50, 100, 150, 300, 600, 1000},
       [](int n) { WindowSpec s; s.features = n; return s; }},
      {"satellites", {8, 15, 30, 60}, [](int n) { WindowSpec s; s.satellites = n; return s; }},
  };
  auto ms = [](double s) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(3) << 1e3 * s;
    return o.str();
  };
  for (const Sweep& sw : sweeps) {
    out << "\n#### imgiv scaling with " << sw.name
        << " (others at the reference; CPU medians of interleaved rounds, ms)\n\n"
        << "| " << sw.name << " | unknowns | rows | linearize ×4 | factorize+solve ×4 | GN 4 it. | marginalize | "
           "relin.+fact. at the solution | integrity exact | integrity bounds | total (GN+marg.+relin.+exact) |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<double> x, unk, rws, lin, fs, gn, marg, relin, integ, bounds, total;
    for (int n : sw.sizes) {
      StageMedians m;
      try {
        m = timeWindow(sw.make(n), 1.5);
      } catch (const std::exception& e) {
        out << "| " << n << " | (not built: " << e.what() << ") |\n";
        std::cerr << "scaling " << sw.name << " " << n << ": " << e.what() << "\n";
        continue;
      }
      out << "| " << n << " | " << m.unknowns << " | " << m.rows << " | " << ms(m.linearize) << " | "
          << ms(m.factor_solve) << " | " << ms(m.solve) << " | " << ms(m.marginalize) << " | " << ms(m.relinearize)
          << " | " << ms(m.integrity) << " | " << ms(m.bounds) << " | " << ms(m.total) << " |\n";
      std::cout << "scaling " << sw.name << " = " << n << ": " << m.unknowns << " unknowns, " << m.rows
                << " rows, total " << ms(m.total) << " ms\n"
                << std::flush;
      x.push_back(n);
      unk.push_back(m.unknowns);
      rws.push_back(m.rows);
      lin.push_back(m.linearize);
      fs.push_back(m.factor_solve);
      gn.push_back(m.solve);
      marg.push_back(m.marginalize);
      relin.push_back(m.relinearize);
      integ.push_back(m.integrity);
      bounds.push_back(m.bounds);
      total.push_back(m.total);
    }
    if (x.size() >= 2) {
      auto e = [&](const std::vector<double>& y) {
        std::ostringstream o;
        o << std::fixed << std::setprecision(2) << growthExponent(x, y);
        return o.str();
      };
      out << "| **exponent** | " << e(unk) << " | " << e(rws) << " | " << e(lin) << " | " << e(fs) << " | " << e(gn)
          << " | " << e(marg) << " | " << e(relin) << " | " << e(integ) << " | " << e(bounds) << " | " << e(total)
          << " |\n";
    }
  }
  return out.str();
}

std::string ms(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << 1e3 * s;
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  const std::string markdown = takeOption(args, "markdown");
  const bool scaling = !takeFlag(args, "no-scaling");
  std::string reps = "--benchmark_repetitions=11", aggregates = "--benchmark_report_aggregates_only=true";
  args.push_back(reps.data());
  args.push_back(aggregates.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  Reference& r = reference();
  std::cout << "reference window: " << r.window.describe() << "\n"
            << "pseudorange residual RMS at the truth: " << r.window.truth_pseudorange_rms_m << " m\n"
            << "nnz(L) = " << r.stages.factorization().factorNonZeros() << ", cost initial "
            << r.window.graph.error(r.window.initial) << " -> after 4 GN iterations "
            << r.window.graph.error(r.stages.values()) << "\n";
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::ostringstream md;
  md << "\n### imgiv stages on the reference window (1 thread, Google Benchmark medians of 11)\n\n"
     << "Window: " << r.window.describe() << ".\n\n| stage | CPU [ms] | wall [ms] |\n|---|---|---|\n";
  const std::vector<std::pair<std::string, std::string>> names = {
      {"BM_Linearize4", "linearization ×4"},
      {"BM_FactorizeSolve4", "factorization + solve ×4"},
      {"BM_GaussNewton4", "Gauss-Newton, 4 iterations (the two above + retract + final cost)"},
      {"BM_Marginalize", "marginalization of the oldest keyframe (+ its landmarks)"},
      {"BM_Integrity", "integrity: selected inverse, P, hat rows, leverages, tests, exact max slopes, PEB"},
      {"BM_IntegritySlopeBounds", "integrity with the slope bounds (no solves)"},
      {"BM_IntegrityWithRelinearization", "integrity (exact) incl. relinearization + factorization at the solution"},
      {"BM_Epoch", "epoch total (GN 4 + marginalization + integrity exact incl. relin.)"}};
  const auto& cpu = reporter.cpu_medians;
  for (const auto& [key, label] : names)
    if (reporter.medians.count(key))
      md << "| " << label << " | " << ms(cpu.at(key)) << " | " << ms(reporter.medians.at(key)) << " |\n";
  if (cpu.count("BM_Integrity") && cpu.count("BM_GaussNewton4") && cpu.count("BM_IntegritySlopeBounds"))
    md << "\nintegrity / own 4-iteration solve (CPU) = " << std::setprecision(3)
       << cpu.at("BM_Integrity") / cpu.at("BM_GaussNewton4") << " exact, "
       << cpu.at("BM_IntegritySlopeBounds") / cpu.at("BM_GaussNewton4")
       << " with the slope bounds (target ≤ 0.30, judged on the exact variant: the bounds' PEB is "
       << r.bounds_hpeb << " m here)\n";
  if (scaling) md << scalingTables();
  std::cout << md.str();
  if (!markdown.empty()) {
    std::ofstream f(markdown, std::ios::app);
    f << md.str();
  }
  benchmark::Shutdown();
  return 0;
}
