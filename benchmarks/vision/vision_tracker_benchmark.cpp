// Time per 752x480 frame of the feature tracker on one core (cv::setNumThreads(1)), on the
// EuRoC V1_01 excerpt held in memory. Each iteration tracks one frame; the sequence is played
// forwards then backwards so the tracker always sees consecutive views. Counters: median and
// p99 of the per-frame wall time over all iterations, features per frame.
//   vision_tracker_benchmark [--benchmark_min_time=2]
// The excerpt is one of the real recordings: eurocDir() reads them from their default location,
// overridden by $IMGIV_DATA.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "imgiv/vision/feature_tracker.h"
#include "imgiv/vision/image_sequence.h"

namespace fs = std::filesystem;
using namespace imgiv::vision;

namespace {

fs::path eurocDir() {
  const char* env = std::getenv("IMGIV_DATA");
  return fs::path(env ? std::string(env) : std::string(IMGIV_SOURCE_DIR) + "/../shared/data") /
         "vision/euroc-v1_01-micro";
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

void runTracker(benchmark::State& state, bool gyro_like_prediction) {
  const fs::path dir = eurocDir();
  if (!fs::exists(dir / "cam0/data.csv")) {
    state.SkipWithError(("EuRoC excerpt not found at " + dir.string()).c_str());
    return;
  }
  cv::setNumThreads(1);
  std::shared_ptr<const CameraModel> cam = loadDatasetCamera(dir.string());
  std::vector<cv::Mat> frames;
  for (const ImageEntry& e : readEurocImageList((dir / "cam0").string()))
    frames.push_back(cv::imread(e.path, cv::IMREAD_GRAYSCALE));
  TrackerOptions opt;
  opt.max_features = static_cast<int>(state.range(0));
  FeatureTracker tracker(cam, opt);
  std::vector<double> ms, cpu;
  double features = 0, lk = 0, ransac = 0, detect = 0;
  std::int64_t t_ns = 0;
  long k = 0;
  const long n = static_cast<long>(frames.size());
  // The first frame (full detection, OpenCV's lazy initialization) is outside the timing.
  tracker.track(t_ns, frames[0]);
  for (auto _ : state) {
    ++k;
    const long period = 2 * (n - 1);
    const long phase = k % period;
    const cv::Mat& img = frames[phase < n ? phase : period - phase];
    t_ns += 50'000'000;
    const std::optional<Eigen::Matrix3d> R =
        gyro_like_prediction ? std::optional<Eigen::Matrix3d>(Eigen::Matrix3d::Identity()) : std::nullopt;
    const FrameResult r = tracker.track(t_ns, img, R);
    benchmark::DoNotOptimize(r.features.data());
    ms.push_back(r.stats.time_ms);
    cpu.push_back(r.stats.cpu_ms);
    lk += r.stats.lk_ms;
    ransac += r.stats.ransac_ms;
    detect += r.stats.detect_ms;
    features += static_cast<double>(r.features.size());
  }
  if (ms.empty()) return;
  state.counters["median_ms"] = percentile(ms, 0.5);
  state.counters["p99_ms"] = percentile(ms, 0.99);
  state.counters["max_ms"] = percentile(ms, 1.0);
  const double n_it = static_cast<double>(ms.size());
  state.counters["cpu_median_ms"] = percentile(cpu, 0.5);
  state.counters["cpu_p99_ms"] = percentile(cpu, 0.99);
  state.counters["features"] = features / n_it;
  state.counters["lk_ms"] = lk / n_it;
  state.counters["ransac_ms"] = ransac / n_it;
  state.counters["detect_ms"] = detect / n_it;
}

void BM_TrackEurocFrame(benchmark::State& state) { runTracker(state, false); }
void BM_TrackEurocFrameGyroAided(benchmark::State& state) { runTracker(state, true); }

}  // namespace

BENCHMARK(BM_TrackEurocFrame)->Arg(150)->Arg(300)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrackEurocFrameGyroAided)->Arg(150)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
