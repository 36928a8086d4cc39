// imgiv's smoother epoch, stage by stage, on windows built from the sports-field simulation
// (benchmarks/window/reference_window.h; issue 9):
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

#include "bench_report.h"
#include "imgiv_stages.h"
#include "reference_window.h"

using namespace imgiv;
using namespace imgiv::bench;

namespace {

struct Reference {
  ReferenceWindow window = buildReferenceWindow();
  ImgivStages stages{window};
  Reference() {
    stages.gaussNewton();
    stages.prepareIntegrity();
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
      chol.factorize(system);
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
BENCHMARK(BM_IntegrityWithRelinearization)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Epoch)->Unit(benchmark::kMicrosecond);

// --- scaling ---
struct StageMedians {
  int unknowns = 0, rows = 0;
  double linearize = 0, factor_solve = 0, solve = 0, marginalize = 0, integrity = 0, total = 0;
};

StageMedians timeWindow(const WindowSpec& spec, double budget_s) {
  const ReferenceWindow w = buildReferenceWindow(spec);
  ImgivStages s(w);
  std::vector<double> lin, fs, gn, marg, integ, total;
  const auto start = std::chrono::steady_clock::now();
  for (int round = 0; round < 201; ++round) {
    using Clock = std::chrono::steady_clock;
    ImgivStages::GnTimes t;
    const auto t0 = Clock::now();
    s.gaussNewton(&t);
    const auto t1 = Clock::now();
    MarginalizationResult m = s.marginalizeOldest();
    benchmark::DoNotOptimize(m.prior.get());
    const auto t2 = Clock::now();
    s.prepareIntegrity();
    benchmark::DoNotOptimize(s.integrity());
    const auto t3 = Clock::now();
    lin.push_back(t.linearize_s);
    fs.push_back(t.factor_solve_s);
    gn.push_back(seconds(t0, t1));
    marg.push_back(seconds(t1, t2));
    integ.push_back(seconds(t2, t3));
    total.push_back(seconds(t0, t3));
    if (round >= 6 && seconds(start, Clock::now()) > budget_s) break;
  }
  StageMedians r;
  r.unknowns = w.unknowns();
  r.rows = w.rows();
  r.linearize = median(lin);
  r.factor_solve = median(fs);
  r.solve = median(gn);
  r.marginalize = median(marg);
  r.integrity = median(integ);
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
       [](int n) {
         WindowSpec s;
         s.features = n;
         s.max_tracked_features = std::max(600, 2 * n);
         return s;
       }},
      {"satellites", {8, 15, 30, 60}, [](int n) { WindowSpec s; s.satellites = n; return s; }},
  };
  auto ms = [](double s) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(3) << 1e3 * s;
    return o.str();
  };
  for (const Sweep& sw : sweeps) {
    out << "\n#### imgiv scaling with " << sw.name
        << " (others at the reference; medians of interleaved rounds, ms)\n\n"
        << "| " << sw.name << " | unknowns | rows | linearize ×4 | factorize+solve ×4 | GN 4 it. | marginalize | "
           "integrity (incl. relin.+fact.) | total |\n|---|---|---|---|---|---|---|---|---|\n";
    std::vector<double> x, lin, fs, gn, marg, integ, total;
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
          << ms(m.factor_solve) << " | " << ms(m.solve) << " | " << ms(m.marginalize) << " | " << ms(m.integrity)
          << " | " << ms(m.total) << " |\n";
      std::cout << "scaling " << sw.name << " = " << n << ": " << m.unknowns << " unknowns, " << m.rows
                << " rows, total " << ms(m.total) << " ms\n"
                << std::flush;
      x.push_back(n);
      lin.push_back(m.linearize);
      fs.push_back(m.factor_solve);
      gn.push_back(m.solve);
      marg.push_back(m.marginalize);
      integ.push_back(m.integrity);
      total.push_back(m.total);
    }
    if (x.size() >= 2) {
      auto e = [&](const std::vector<double>& y) {
        std::ostringstream o;
        o << std::fixed << std::setprecision(2) << growthExponent(x, y);
        return o.str();
      };
      out << "| **exponent** | | | " << e(lin) << " | " << e(fs) << " | " << e(gn) << " | " << e(marg) << " | "
          << e(integ) << " | " << e(total) << " |\n";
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
     << "Window: " << r.window.describe() << ".\n\n| stage | median [ms] |\n|---|---|\n";
  const std::vector<std::pair<std::string, std::string>> names = {
      {"BM_Linearize4", "linearization ×4"},
      {"BM_FactorizeSolve4", "factorization + solve ×4"},
      {"BM_GaussNewton4", "Gauss-Newton, 4 iterations (the two above + retract + final cost)"},
      {"BM_Marginalize", "marginalization of the oldest keyframe (+ its landmarks)"},
      {"BM_Integrity", "integrity: selected inverse, P, hat rows, leverages, tests, PEB"},
      {"BM_IntegrityWithRelinearization", "integrity incl. relinearization + factorization at the solution"},
      {"BM_Epoch", "epoch total (GN 4 + marginalization + integrity incl. relin.)"}};
  for (const auto& [key, label] : names)
    if (reporter.medians.count(key)) md << "| " << label << " | " << ms(reporter.medians.at(key)) << " |\n";
  if (reporter.medians.count("BM_Integrity") && reporter.medians.count("BM_GaussNewton4"))
    md << "\nintegrity / own 4-iteration solve = "
       << std::setprecision(3) << reporter.medians.at("BM_Integrity") / reporter.medians.at("BM_GaussNewton4")
       << " (target ≤ 0.30); with relinearization "
       << reporter.medians.at("BM_IntegrityWithRelinearization") / reporter.medians.at("BM_GaussNewton4") << "\n";
  if (scaling) md << scalingTables();
  std::cout << md.str();
  if (!markdown.empty()) {
    std::ofstream f(markdown, std::ios::app);
    f << md.str();
  }
  benchmark::Shutdown();
  return 0;
}
