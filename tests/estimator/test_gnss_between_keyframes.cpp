// GNSS epochs between keyframes in the window (EstimatorOptions::gnss_between_keyframes): the
// factors the estimator holds against a count made here from the epochs' results, and the
// multipath term of such an epoch (GnssErrorStates::termsBetween) against a Monte Carlo of the
// Gauss-Markov process stepped at the receiver's 10 Hz from the keyframe to the epoch.
#include <cmath>
#include <deque>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/estimator/estimator.h"
#include "imgiv/estimator/gnss_error_states.h"
#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/spp.h"
#include "imgiv/sim/dataset_csv.h"
#include "dataset_feed.h"
#include "sim_dataset.h"

namespace imgiv::estimator {
namespace {

using Vector1 = Eigen::Matrix<double, 1, 1>;

// The results of a 40 s GNSS/INS run of the simulated sports field, every epoch.
std::vector<EpochResult> run(const EstimatorOptions& eo) {
  const std::string data = testing::simulatedDataset(40.0, false);
  Estimator est(eo);
  std::vector<EpochResult> results;
  testing::feedDataset(data, est, 0.004, [&](double t, const std::vector<factors::SatelliteMeasurement>& meas) {
    results.push_back(*est.addGnss(t, meas));
    return true;
  });
  return results;
}

// Pseudoranges the window should hold at the last keyframe: the satellites of its
// window_size keyframes and, with epochs between keyframes attached, of the epochs after the
// oldest of them that come `interval` or more after the last keyframe or attached epoch.
int expectedPseudoranges(const std::vector<EpochResult>& results, int window_size, bool between, double interval) {
  std::deque<std::size_t> window;
  for (std::size_t n = 0; n < results.size(); ++n)
    if (results[n].keyframe) {
      window.push_back(n);
      if (static_cast<int>(window.size()) > window_size) window.pop_front();
    }
  int count = 0;
  double last = -1e300;
  for (std::size_t n = window.front(); n < results.size(); ++n) {
    if (!results[n].keyframe && !(between && results[n].t_s - last >= interval - 1e-6)) continue;
    count += results[n].satellites;
    last = results[n].t_s;
  }
  return count;
}

TEST(GnssBetweenKeyframes, EveryEpochAfterTheOldestKeyframeIsInTheWindow) {
  EstimatorOptions eo;
  eo.gravity_magnitude = 9.78772785394422;
  eo.keyframe_interval_s = 1.5;
  eo.time_budget_s = 10.0;  // the status is checked, not the machine
  for (const auto& [between, interval] : {std::pair{false, 0.0}, std::pair{true, 0.0}, std::pair{true, 0.5}}) {
    eo.gnss_between_keyframes = between;
    eo.gnss_between_interval_s = interval;
    const std::vector<EpochResult> results = run(eo);
    std::size_t last = results.size();
    while (last > 0 && !results[last - 1].keyframe) --last;
    ASSERT_GT(last, 0u);
    // The counts of the last keyframe's result, before the epochs after it were attached.
    const std::vector<EpochResult> upto(results.begin(), results.begin() + static_cast<std::ptrdiff_t>(last));
    const FactorCounts& c = upto.back().factors;
    EXPECT_EQ(c.pseudorange, expectedPseudoranges(upto, eo.window_size, between, interval))
        << "between " << between << " interval " << interval;
    EXPECT_EQ(c.doppler, c.pseudorange) << "between " << between;  // the simulator gives every Doppler
    EXPECT_EQ(upto.back().status, EpochStatus::kOk) << upto.back().reason;
  }
}

TEST(GnssBetweenKeyframes, MultipathTermIsTheProcessConditionalOnTheKeyframeState) {
  // x at 10 Hz from the keyframe's x_i: x_{n+1} = φ₀ x_n + w_n, φ₀ = exp(−0.1/τ). termsBetween
  // says s x(t) = (φ s) x_i + ν with var ν its innovation variance; the residual
  // s x(t) − (φ s) x_i over many draws must have that variance and no correlation with x_i.
  factors::SatelliteMeasurement m;
  m.sat_id = 7;
  m.sigma_multipath_m = 0.5;
  m.multipath_tau_s = 15.0;
  m.sigma_ionosphere_m = 0.8;
  m.ionosphere_tau_s = 1800.0;
  GnssErrorStates states(GnssErrorStates::Options{});
  Values values;
  std::vector<Factor::shared_ptr> links;
  states.termsFor(m, 3, 10.0, values, values, links);
  const double dt = 1.4;
  double innovation = 0.0;
  const auto terms = states.termsBetween(m, 3, 10.0, 10.0 + dt, values, values, links, &innovation);
  ASSERT_EQ(terms.size(), 2u);
  EXPECT_EQ(states.size(), 2u);  // keyframe 3's states, no new ones
  std::mt19937 rng(17);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double phi0 = std::exp(-0.1 / m.multipath_tau_s);
  const int kDraws = 200000;
  double sum2 = 0.0, cross = 0.0;
  for (int d = 0; d < kDraws; ++d) {
    const double x_i = n01(rng);
    double x = x_i;
    for (int s = 0; s < 14; ++s) x = phi0 * x + std::sqrt(1.0 - phi0 * phi0) * n01(rng);
    const double nu = m.sigma_multipath_m * x - terms[0].scale_m * x_i;
    sum2 += nu * nu;
    cross += nu * x_i;
  }
  const double mp_innovation = innovation - (1.0 - std::exp(-2.0 * dt / 1800.0)) * 0.8 * 0.8;
  EXPECT_NEAR(sum2 / kDraws / mp_innovation, 1.0, 0.02);
  EXPECT_NEAR(cross / kDraws, 0.0, 3.0 * std::sqrt(mp_innovation / kDraws));
}

}  // namespace
}  // namespace imgiv::estimator
