// The back end on a synthetic window of the reference shape: 10 keyframes × 20-dim states
// (p 3, q 3, v 3, biases 6, clocks 4, drift 1) + yaw, 150 inverse depths each seen by 3–10
// keyframes (2-row factors over anchor pose, observing pose and depth), IMU factors of 15
// rows between consecutive keyframes, 300 one-state pseudorange rows (p, clocks, yaw) and a
// dense prior on the oldest keyframe. Landmarks are eliminated first, the newest keyframe last.
//
// Stages: assembly (linearize + fill H), numeric factorization, solve, selected inversion of
// the newest keyframe's block, all leverages (full selected inversion + a_mᵀ Σ a_m). After
// the run it prints the medians and the ratio (selected inversion + all leverages) / numeric
// factorization, which should stay at or below 2, twice: from the medians of the stages timed
// each in its own loop (hot caches), and from 101 rounds that run the three stages in turn, as
// an estimator's epoch does (the figure to quote: a load that comes and goes weighs on all
// three alike).
#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include <benchmark/benchmark.h>

#include "window/fresh_factorization.h"
#include "core_test_problems.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/sparse_linear_system.h"

using namespace imgiv;
using namespace imgiv::testing;

namespace {

struct Window {
  FactorGraph graph;
  Values values;
  OrderingConstraints ordering;
  std::vector<Key> newest;
};

Window makeReferenceWindow(unsigned seed = 1) {
  constexpr int kKeyframes = 10, kLandmarks = 150, kPseudoranges = 300;
  const char kBlockChars[6] = {'p', 'q', 'v', 'b', 'c', 'd'};
  const int kBlockDims[6] = {3, 3, 3, 6, 4, 1};
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto M = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = normal(rng);
    return m;
  };
  auto v = [&](int r) { return Eigen::VectorXd(M(r, 1)); };
  Window w;
  auto key = [&](int block, int k) { return Symbol(kBlockChars[block], k); };
  for (int k = 0; k < kKeyframes; ++k)
    for (int b = 0; b < 6; ++b) {
      insertZeroVector(w.values, key(b, k), kBlockDims[b]);
      w.ordering.groups[key(b, k)] = (k == kKeyframes - 1) ? 2 : 1;
      if (k == kKeyframes - 1) w.newest.push_back(key(b, k));
    }
  const Key yaw = Symbol('y', 0);
  insertZeroVector(w.values, yaw, 1);
  w.ordering.groups[yaw] = 1;
  // Prior on the oldest keyframe (20 rows, dense).
  {
    std::vector<Key> keys;
    std::vector<Eigen::MatrixXd> A;
    for (int b = 0; b < 6; ++b) keys.push_back(key(b, 0)), A.push_back(M(20, kBlockDims[b]));
    w.graph.emplace<LinearFactor>(keys, A, v(20), NoiseModel::Isotropic(20, 1.0), SensorBlock::kPrior);
  }
  // IMU: 15 rows over (p, q, v, b) of k and k+1.
  for (int k = 0; k + 1 < kKeyframes; ++k) {
    std::vector<Key> keys;
    std::vector<Eigen::MatrixXd> A;
    for (int kk : {k, k + 1})
      for (int b = 0; b < 4; ++b) keys.push_back(key(b, kk)), A.push_back(M(15, kBlockDims[b]));
    w.graph.emplace<LinearFactor>(keys, A, v(15), NoiseModel::Isotropic(15, 1.0), SensorBlock::kImu, k);
    // Clock random walk: 5 rows over (c, d) of k and k+1.
    w.graph.emplace<LinearFactor>(std::vector<Key>{key(4, k), key(5, k), key(4, k + 1), key(5, k + 1)},
                                  std::vector<Eigen::MatrixXd>{M(5, 4), M(5, 1), M(5, 4), M(5, 1)}, v(5),
                                  NoiseModel::Isotropic(5, 1.0), SensorBlock::kOther, k);
  }
  // Vision: each landmark anchored in its first keyframe, seen by 3–10 keyframes.
  std::uniform_int_distribution<int> seen(3, 10);
  for (int l = 0; l < kLandmarks; ++l) {
    const Key lk = Symbol('l', l);
    insertZeroVector(w.values, lk, 1);
    w.ordering.groups[lk] = 0;
    const int n = seen(rng);
    std::uniform_int_distribution<int> first(0, kKeyframes - n);
    const int a = first(rng);
    for (int j = a + 1; j < a + n; ++j)
      w.graph.emplace<LinearFactor>(std::vector<Key>{key(0, a), key(1, a), key(0, j), key(1, j), lk},
                                    std::vector<Eigen::MatrixXd>{M(2, 3), M(2, 3), M(2, 3), M(2, 3), M(2, 1)}, v(2),
                                    NoiseModel::Isotropic(2, 1.0), SensorBlock::kVision, l);
  }
  // Pseudoranges: one row over (p, c, yaw) of a keyframe.
  for (int m = 0; m < kPseudoranges; ++m) {
    const int k = m % kKeyframes;
    w.graph.emplace<LinearFactor>(std::vector<Key>{key(0, k), key(4, k), yaw},
                                  std::vector<Eigen::MatrixXd>{M(1, 3), M(1, 4), M(1, 1)}, v(1),
                                  NoiseModel::Isotropic(1, 1.0), SensorBlock::kGnss, m);
  }
  return w;
}

struct Fixture {
  Window window = makeReferenceWindow();
  SparseLinearSystem system{window.graph, window.values};
  CholmodFactorization chol;
  SelectedInverse selected{chol};
  Fixture() {
    system.linearize(window.values);
    chol.analyze(system, window.ordering);
    chol.factorize(system);
  }
  int newestFirstPosition() const {
    int first = chol.dimension();
    for (Key k : window.newest) {
      const int b = system.blockIndex(k);
      for (int d = 0; d < system.blockDim(b); ++d) {
        const int col = system.blockOffset(b) + d;
        const auto& perm = chol.permutation();
        first = std::min(first, static_cast<int>(std::find(perm.begin(), perm.end(), col) - perm.begin()));
      }
    }
    return first;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_Assembly(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    f.system.forgetLinearizations();  // a full assembly each time, not the kept linearizations
    f.system.linearize(f.window.values);
    benchmark::DoNotOptimize(f.system.hessianValues().data());
  }
}
void BM_NumericFactorization(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) bench::factorizeAfresh(f.chol, f.system);  // the same H each time
}
void BM_Solve(benchmark::State& state) {
  Fixture& f = fixture();
  Eigen::VectorXd x(f.system.dimension());
  for (auto _ : state) {
    x = -f.system.gradient();
    f.chol.solveInPlace(x);
    benchmark::DoNotOptimize(x.data());
  }
}
void BM_SelectedInversionNewestKeyframe(benchmark::State& state) {
  Fixture& f = fixture();
  const int first = f.newestFirstPosition();
  for (auto _ : state) f.selected.compute(first);
}
void BM_FullSelectedInversion(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) f.selected.compute();
}
void BM_LeveragesFromSelectedInverse(benchmark::State& state) {
  Fixture& f = fixture();
  f.selected.compute();
  Marginals marginals(f.system, f.selected);
  for (auto _ : state) {
    Eigen::VectorXd h = marginals.leverages();
    benchmark::DoNotOptimize(h.data());
  }
}
void BM_AllLeverages(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    f.selected.compute();
    Marginals marginals(f.system, f.selected);
    Eigen::VectorXd h = marginals.leverages();
    benchmark::DoNotOptimize(h.data());
  }
}

BENCHMARK(BM_Assembly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NumericFactorization)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Solve)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SelectedInversionNewestKeyframe)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullSelectedInversion)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LeveragesFromSelectedInverse)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AllLeverages)->Unit(benchmark::kMicrosecond);

// Keeps the median of each benchmark, to print the ratio measured in this run.
class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.aggregate_name == "median") medians[run.run_name.function_name] = run.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> medians;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  std::string reps = "--benchmark_repetitions=15", aggregates = "--benchmark_report_aggregates_only=true";
  args.push_back(reps.data());
  args.push_back(aggregates.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  {
    Fixture& f = fixture();
    std::cout << "reference window: " << f.system.dimension() << " unknowns, " << f.system.rows() << " rows, "
              << f.system.numBlocks() << " blocks, nnz(L) = " << f.chol.factorNonZeros() << "\n";
  }
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& m = reporter.medians;
  if (m.count("BM_NumericFactorization") && m.count("BM_SelectedInversionNewestKeyframe") && m.count("BM_AllLeverages")) {
    const double ratio = (m.at("BM_SelectedInversionNewestKeyframe") + m.at("BM_AllLeverages")) /
                         m.at("BM_NumericFactorization");
    std::cout << "ratio of the medians above (stages timed one after the other) = " << ratio << "\n";
  }
  // The same ratio with the three stages interleaved round by round, so that a load that
  // comes and goes on a shared machine weighs on all of them alike: the figure to quote.
  {
    Fixture& f = fixture();
    const int first = f.newestFirstPosition();
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    std::vector<double> fact, newest, leverages;
    for (int round = 0; round < 101; ++round) {
      auto t0 = Clock::now();
      bench::factorizeAfresh(f.chol, f.system);
      auto t1 = Clock::now();
      f.selected.compute(first);
      auto t2 = Clock::now();
      f.selected.compute();
      Eigen::VectorXd h = Marginals(f.system, f.selected).leverages();
      benchmark::DoNotOptimize(h.data());
      auto t3 = Clock::now();
      fact.push_back(seconds(t0, t1));
      newest.push_back(seconds(t1, t2));
      leverages.push_back(seconds(t2, t3));
    }
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    const double ratio = (median(newest) + median(leverages)) / median(fact);
    std::cout << "interleaved medians: numeric factorization " << 1e6 * median(fact) << " us, selected inversion (newest) "
              << 1e6 * median(newest) << " us, all leverages " << 1e6 * median(leverages) << " us\n"
              << "ratio (selected inversion newest + all leverages) / numeric factorization = " << ratio
              << (ratio <= 2.0 ? "  (target <= 2: met)" : "  (target <= 2: MISSED)") << "\n";
  }
  benchmark::Shutdown();
  return 0;
}
