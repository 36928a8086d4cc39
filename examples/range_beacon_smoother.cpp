// A client of core's FixedLagSmoother with no GNSS, IMU or camera: a vehicle moving in the
// plane under a constant-velocity model, ranged by four fixed beacons, smoothed over a lag of
// a few seconds with the application's own factors (range_beacon_factors.h).
//
// The truth is drawn from the motion model itself (white-noise acceleration, fixed seed), the
// ranges with Gaussian noise, and now and then one range carries a gross error. After each
// update the new ranges' post-fit residuals are tested, and a range beyond 5 σ is removed
// again through its handle (factors_to_remove), as an integrity layer excludes a measurement.
//
// It checks itself and exits 1 when the result is wrong: the RMS position error against the
// truth, and the normalized estimation error squared (NEES) of the position, eᵀ P⁻¹ e with P
// from the smoother's Marginals, averaged over the run (2 for a consistent 2-D estimate).
//   build/examples/range_beacon_smoother [seconds [seed]]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <vector>

#include <Eigen/Cholesky>

#include "imgiv/core/fixed_lag_smoother.h"
#include "range_beacon_factors.h"

using namespace imgiv;
using examples::PlanarState;
using symbol_shorthand::X;

namespace {

struct PositionError {
  double squared_m2 = 0.0;  // |p̂ − p|²
  double nees = 0.0;        // (p̂ − p)ᵀ P⁻¹ (p̂ − p)
};

PositionError positionError(const PlanarState& estimate, const PlanarState& truth, const Eigen::Matrix2d& P) {
  const Eigen::Vector2d e = estimate.head<2>() - truth.head<2>();
  return {e.squaredNorm(), e.dot(P.ldlt().solve(e))};
}

struct RunningMean {
  double sum = 0.0;
  int count = 0;
  void add(double x) { sum += x, ++count; }
  double mean() const { return count > 0 ? sum / count : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  const double duration_s = argc > 1 ? std::atof(argv[1]) : 200.0;
  const double dt = 0.5, q = 0.005;  // keyframe interval (s), acceleration density (m²/s³)
  const double sigma_range_m = 0.5, outlier_m = 25.0, exclusion_sigmas = 5.0;
  const std::vector<Eigen::Vector2d> beacons{{-200.0, -200.0}, {200.0, -200.0}, {200.0, 200.0}, {-200.0, 200.0}};
  std::mt19937 rng(argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 20240611u);
  std::normal_distribution<double> normal;
  std::bernoulli_distribution heard(0.75);

  FixedLagSmootherParams params;
  params.lag_s = 3.0;
  params.optimizer.max_iterations = 20;
  FixedLagSmoother smoother(params);

  const Eigen::Matrix4d F = examples::ConstantVelocityModel::transition(dt);
  const Eigen::Matrix4d Q_sqrt = examples::ConstantVelocityModel::processCovariance(dt, q).llt().matrixL();
  auto gaussian4 = [&] { return PlanarState(normal(rng), normal(rng), normal(rng), normal(rng)); };
  const Eigen::Matrix4d P0 = Eigen::Vector4d(4.0, 4.0, 0.25, 0.25).asDiagonal();

  std::vector<PlanarState> truth{PlanarState(-40.0, -20.0, 0.8, 0.3)};
  // The estimate and position covariance of each state at its last update in the window: the
  // smoothed one, a lag after its time.
  std::map<std::uint64_t, std::pair<PlanarState, Eigen::Matrix2d>> smoothed;
  RunningMean newest_sq, newest_nees, smoothed_sq, smoothed_nees;
  int outliers = 0, exclusions = 0, reuses = 0, analyses = 0;
  const int steps = static_cast<int>(duration_s / dt);
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    if (k > 0) truth.push_back(F * truth.back() + Q_sqrt * gaussian4());
    FactorGraph arrived;
    Values guess;
    if (k == 0) {
      const PlanarState mean = truth[0] + Eigen::Matrix4d(P0.llt().matrixL()) * gaussian4();
      arrived.emplace<examples::StatePriorFactor>(X(0), mean, P0);
      guess.insert(X(0), mean);
    } else {
      arrived.emplace<examples::ConstantVelocityFactor>(X(k - 1), X(k), dt, q, k);
      guess.insert(X(k), PlanarState(F * smoother.calculateEstimate<PlanarState>(X(k - 1))));
    }
    std::vector<int> ranged;
    for (int b = 0; b < static_cast<int>(beacons.size()); ++b) {
      if (!heard(rng)) continue;
      double range = (truth[k].head<2>() - beacons[b]).norm() + sigma_range_m * normal(rng);
      if (k % 60 == 37 && ranged.empty()) {  // a gross error on the first range heard
        range += outlier_m;
        ++outliers;
      }
      arrived.emplace<examples::RangeFactor>(X(k), beacons[b], range, sigma_range_m, b);
      ranged.push_back(b);
    }
    FixedLagSmootherResult r = smoother.update(arrived, guess, {{X(k), t}});
    const std::vector<Key> marginalized = r.marginalized_keys;
    // Exclusion, one range at a time: the new range with the largest post-fit residual, if
    // beyond 5 σ, leaves again (its handle to factors_to_remove) and the window is solved
    // without it, until every new range left passes.
    std::vector<FactorHandle> candidates = r.new_factor_handles;
    for (;;) {
      FactorHandle worst = 0;
      double worst_sigmas = exclusion_sigmas;
      for (FactorHandle h : candidates) {
        if (!smoother.graph().contains(h)) continue;
        const Factor& f = *smoother.graph().at(h);
        if (!dynamic_cast<const examples::RangeFactor*>(&f)) continue;
        const double sigmas = std::abs(f.whitenedError(smoother.values())[0]);
        if (sigmas > worst_sigmas) worst = h, worst_sigmas = sigmas;
      }
      if (worst_sigmas == exclusion_sigmas) break;
      r = smoother.update(FactorGraph(), Values(), {}, {worst});
      ++exclusions;
    }
    if (!r.optimizer.converged() && r.optimizer.termination != OptimizerResult::Termination::kMaxIterations) {
      std::fprintf(stderr, "update %d: the solve failed (%s)\n", k, toString(r.optimizer.termination).c_str());
      return 1;
    }
    reuses = r.analysis_reuses;
    analyses = r.analyses;
    for (Key key : marginalized) {
      const std::uint64_t j = symbolIndex(key);
      const auto& [estimate, P] = smoothed.at(j);
      const PositionError e = positionError(estimate, truth[j], P);
      smoothed_sq.add(e.squared_m2);
      smoothed_nees.add(e.nees);
      smoothed.erase(j);
    }
    Marginals marginals = smoother.marginals();
    for (Key key : smoother.values().keys())
      smoothed[symbolIndex(key)] = {smoother.calculateEstimate<PlanarState>(key),
                                    marginals.marginalCovariance(key).topLeftCorner<2, 2>()};
    const auto& [estimate, P] = smoothed.at(static_cast<std::uint64_t>(k));
    const PositionError e = positionError(estimate, truth[k], P);
    newest_sq.add(e.squared_m2);
    newest_nees.add(e.nees);
  }

  const double rms_newest = std::sqrt(newest_sq.mean()), rms_smoothed = std::sqrt(smoothed_sq.mean());
  std::printf("%d updates over %.0f s, lag %.1f s, window of %zu states\n", steps, duration_s, *params.lag_s,
              smoother.values().size());
  std::printf("position RMS error: newest %.3f m, smoothed (at the lag) %.3f m\n", rms_newest, rms_smoothed);
  std::printf("mean position NEES (2 when consistent): newest %.2f, smoothed %.2f\n", newest_nees.mean(),
              smoothed_nees.mean());
  std::printf("gross range errors %d, excluded %d\n", outliers, exclusions);
  std::printf("symbolic analyses %d, solves that reused one %d\n", analyses, reuses);

  // Bands from the runs of seeds 1–8 (RMS 0.29–0.33 m newest, 0.16–0.19 m smoothed; mean NEES
  // 1.65–2.02 newest, 1.47–2.26 smoothed), chosen so that a covariance off by a factor 2
  // either way fails on this seed (the mean NEES halves or doubles out of [1.2, 3.2]).
  bool ok = true;
  auto check = [&](bool condition, const char* what) {
    if (!condition) std::fprintf(stderr, "FAILED: %s\n", what);
    ok &= condition;
  };
  check(rms_newest < 0.45, "RMS position error of the newest state < 0.45 m");
  check(rms_smoothed < rms_newest, "the smoothed estimate is better than the newest");
  check(newest_nees.mean() > 1.2 && newest_nees.mean() < 3.2, "mean NEES of the newest state in [1.2, 3.2]");
  check(smoothed_nees.mean() > 1.2 && smoothed_nees.mean() < 3.2, "mean NEES of the smoothed state in [1.2, 3.2]");
  check(exclusions == outliers, "every gross range error excluded, nothing else");
  check(reuses >= steps - 10, "the symbolic analysis reused once the window is full");
  return ok ? 0 : 1;
}
