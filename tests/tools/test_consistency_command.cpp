// imgiv consistency: its statistics against known answers, and a small ensemble of the real
// estimator run as a user runs it.
//
// * Statistics (consistency_statistics.h): runs of synthetic errors drawn from N(0, P) with a
//   slow part shared by the epochs of a run (as the GNSS errors are) give a pooled NEES whose
//   bootstrap interval over runs covers 3 in about 95 % of ensembles (counted over 200 of them),
//   and errors scaled by 1.5 give ratios of 1.5 and a NEES of 6.75.
// * The ensemble (8 seeds × 120 s, fault-free, integrity on): the pooled figures of
//   consistency.json equal a recount from the epochs.csv of each run (nees, err_*, sigma_*
//   columns), and meet the targets of a consistent estimator (pooled mean NEES in [2.5, 3.5],
//   RMS(error)/RMS(σ) in [0.8, 1.2] per axis, at most 1 % beyond 3σ per axis) loosened by the
//   half-width of each figure's own 95 % interval over the 8 seeds: eight 120 s runs are eight
//   draws of the slow errors, so their interval is wide (the campaign of 100 seeds in
//   docs/consistency.md is where the targets are met as they stand).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "csv_split.h"
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "consistency_statistics.h"

namespace cs = imgiv::tools::consistency;
namespace fs = std::filesystem;

namespace {

// A run of n epochs: e = s + w, s one slow draw N(0, P/2) for the run, w white N(0, P/2), so
// that e ~ N(0, P) at every epoch and the run's epochs are correlated.
cs::RunSums syntheticRun(std::mt19937_64& rng, int n, double scale) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3d A;
  for (int i = 0; i < 9; ++i) A(i) = g(rng);
  const Eigen::Matrix3d P = A * A.transpose() + 0.3 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d L = (0.5 * P).llt().matrixL();
  const Eigen::Vector3d slow = L * Eigen::Vector3d(g(rng), g(rng), g(rng));
  cs::RunSums r;
  for (int k = 0; k < n; ++k) r.add(scale * (slow + L * Eigen::Vector3d(g(rng), g(rng), g(rng))), P);
  return r;
}

}  // namespace

TEST(ConsistencyStatistics, BootstrapIntervalOverRunsCoversTheTrueNees) {
  std::mt19937_64 rng(7);
  int covered = 0;
  const int ensembles = 200;
  for (int e = 0; e < ensembles; ++e) {
    std::vector<cs::RunSums> runs;
    for (int s = 0; s < 30; ++s) runs.push_back(syntheticRun(rng, 50, 1.0));
    const cs::FigureIntervals iv = cs::bootstrapIntervals(runs, 500, 0.95, 1000 + e);
    covered += iv.nees_mean.lo <= 3.0 && 3.0 <= iv.nees_mean.hi;
  }
  // Binomial(200, 0.95): 95 % of ensembles ± 3 σ (σ = 1.5 %); the percentile bootstrap of 30
  // runs under-covers slightly.
  EXPECT_GE(covered, static_cast<int>(0.88 * ensembles));
  EXPECT_LE(covered, static_cast<int>(0.995 * ensembles));
}

TEST(ConsistencyStatistics, ScaledErrorsGiveTheScaleAsRatio) {
  std::mt19937_64 rng(11);
  cs::RunSums pooled;
  for (int s = 0; s < 400; ++s) pooled.merge(syntheticRun(rng, 20, 1.5));
  const cs::Figures f = cs::figuresOf(pooled);
  EXPECT_NEAR(f.nees_mean, 3.0 * 1.5 * 1.5, 0.35);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.ratio[a], 1.5, 0.06) << a;
  // |e| > 3σ for e ~ N(0, (1.5σ)²): P(|z| > 2) = 4.55 %.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.beyond3[a], 0.0455, 0.012) << a;
  EXPECT_EQ(pooled.epochs, 400 * 20);
  long long counted = pooled.nees_hist.below + pooled.nees_hist.above;
  for (long long c : pooled.nees_hist.counts) counted += c;
  EXPECT_EQ(counted, pooled.epochs);
}

TEST(ConsistencyStatistics, RejectsCovariancesThatAreNotPositiveDefinite) {
  cs::RunSums r;
  r.add(Eigen::Vector3d(1, 2, 3), Eigen::Matrix3d::Zero());
  r.add(Eigen::Vector3d(1, 2, 3), -Eigen::Matrix3d::Identity());
  EXPECT_EQ(r.epochs, 0);
  EXPECT_EQ(r.rejected, 2);
}

namespace {

using imgiv::testing::csvColumns;
using imgiv::testing::csvHeaderLine;
using imgiv::testing::splitCsv;

// The pooled sums recounted from the run's epochs.csv: rows that are solved (ok or degraded)
// and have a truth.
struct ConsistencyRecount {
  long long epochs = 0;
  double nees = 0;
  double e2[3] = {0, 0, 0}, s2[3] = {0, 0, 0};
  long long beyond[3] = {0, 0, 0};
};

void recount(const fs::path& csv, ConsistencyRecount& r) {
  std::ifstream in(csv);
  ASSERT_TRUE(in.good()) << csv;
  std::string line;
  line = csvHeaderLine(in);
  std::map<std::string, std::size_t> col = csvColumns(line);
  const char* err[3] = {"err_e", "err_n", "err_u"};
  const char* sig[3] = {"sigma_e", "sigma_n", "sigma_u"};
  while (std::getline(in, line)) {
    const auto f = splitCsv(line);
    const std::string& status = f[col.at("status")];
    if ((status != "ok" && status != "degraded") || f[col.at("nees")].empty()) continue;
    if (f[col.at("reason")].find("yaw unobservable") != std::string::npos) continue;  // the SPP's answer
    ++r.epochs;
    r.nees += std::stod(f[col.at("nees")]);
    for (int a = 0; a < 3; ++a) {
      const double e = std::stod(f[col.at(err[a])]), s = std::stod(f[col.at(sig[a])]);
      r.e2[a] += e * e;
      r.s2[a] += s * s;
      r.beyond[a] += std::fabs(e) > 3.0 * s;
    }
  }
}

}  // namespace

TEST(ConsistencyCommand, SmallEnsembleIsConsistentWithinItsOwnInterval) {
  const fs::path out = fs::temp_directory_path() / ("imgiv_consistency_" + std::to_string(getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(IMGIV_BINARY) + " consistency --seeds 1:9 --duration 120 --jobs 2 --out " +
                          out.string() + " > " + (out.string() + ".log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream js(out / "consistency.json");
  ASSERT_TRUE(js.good());
  const nlohmann::json j = nlohmann::json::parse(js);
  const nlohmann::json& all = j["all"];

  ConsistencyRecount r;
  for (int seed = 1; seed < 9; ++seed) recount(out / "runs" / ("seed-" + std::to_string(seed)) / "epochs.csv", r);
  ASSERT_GT(r.epochs, 8 * 900);
  EXPECT_EQ(all["epochs"].get<long long>(), r.epochs);
  // The CSV holds 10 significant digits: the recount agrees to that.
  EXPECT_NEAR(all["nees_mean"].get<double>(), r.nees / r.epochs, 1e-6 * r.nees / r.epochs);
  const char* axes[3] = {"e", "n", "u"};
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(all["ratio"][axes[a]].get<double>(), std::sqrt(r.e2[a] / r.s2[a]), 1e-6) << axes[a];
    EXPECT_NEAR(all["beyond_3sigma"][axes[a]].get<double>(), double(r.beyond[a]) / r.epochs, 1e-9) << axes[a];
  }

  // The targets, each loosened by the half-width of its own interval over the 8 seeds.
  auto within = [](const nlohmann::json& value, const nlohmann::json& interval, double lo, double hi) {
    const double v = value.get<double>(), w = 0.5 * (interval[1].get<double>() - interval[0].get<double>());
    return v >= lo - w && v <= hi + w;
  };
  EXPECT_TRUE(within(all["nees_mean"], all["nees_mean_95"], 2.5, 3.5))
      << all["nees_mean"] << " " << all["nees_mean_95"];
  for (const char* a : {"e", "n", "u"}) {
    EXPECT_TRUE(within(all["ratio"][a], all["ratio_95"][a], 0.8, 1.2)) << a << " " << all["ratio"][a] << " "
                                                                        << all["ratio_95"][a];
    EXPECT_TRUE(within(all["beyond_3sigma"][a], all["beyond_3sigma_95"][a], 0.0, 0.01))
        << a << " " << all["beyond_3sigma"][a];
  }
  EXPECT_TRUE(fs::exists(out / "consistency.md"));
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}
