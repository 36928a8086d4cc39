// The estimator's model of the correlated pseudorange errors against the simulator's own
// formula (sim/gnss_simulator.h): the troposphere residual of every satellite at an epoch is
// one zenith value of the receiver times the builder's mapping 1/sin(el), so one state per
// block spans it; and the builder's σ of the ionosphere and multipath states are the
// simulator's scale factors (r_I · I_Klobuchar and σ_mp / sin el) at the same elevation.
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/sim/simulator.h"

using namespace imgiv;

TEST(GnssErrorModel, TroposphereResidualIsOneZenithValueMappedByOneOverSinElevation) {
  sim::SimulationOptions o;
  o.duration_s = 20.0;
  o.simulate_camera = false;
  const sim::SimulationResult r = sim::runSimulation(o);
  const sim::GnssNoiseModel noise;  // the defaults the simulation used
  estimator::GnssNoiseOptions go;
  go.multipath_sigma_m = noise.multipath_sigma_m;
  go.tropo_zenith_sigma_m = noise.tropo_zenith_residual_m;
  go.iono_relative_sigma = noise.iono_relative_residual;
  go.elevation_mask_deg = 0.0;  // every simulated satellite
  const estimator::GnssMeasurementBuilder builder(r.nav, r.gnss.header, go);
  int epochs = 0, compared = 0;
  double zenith_max = 0.0;
  for (std::size_t e = 0; e < r.gnss.epochs.size(); e += 10) {
    const sim::GnssEpochSim& ep = r.gnss.epochs[e];
    const auto meas = builder.build(ep.epoch, ep.antenna_ecef);
    std::map<std::int64_t, const factors::SatelliteMeasurement*> by_sat;
    for (const auto& m : meas) by_sat[m.sat_id] = &m;
    double zenith = NAN;
    for (const sim::GnssObservationTruth& t : ep.truth) {
      const auto it = by_sat.find(t.sat.toIndex());
      ASSERT_NE(it, by_sat.end()) << t.sat.toString();
      const factors::SatelliteMeasurement& m = *it->second;
      // The zenith value this satellite implies; the same for all of them.
      const double z = t.tropo_residual_m / m.troposphere_mapping;
      if (std::isnan(zenith)) zenith = z;
      EXPECT_NEAR(z, zenith, 1e-4 * std::fabs(zenith) + 1e-9) << t.sat.toString();
      // The σ scales of the states: the simulator's, at the builder's elevation.
      EXPECT_NEAR(m.sigma_troposphere_zenith_m, noise.tropo_zenith_residual_m, 1e-15);
      EXPECT_NEAR(m.sigma_multipath_m, noise.multipath_sigma_m / std::sin(t.elevation_rad), 1e-4 * m.sigma_multipath_m);
      EXPECT_NEAR(m.sigma_ionosphere_m, noise.iono_relative_residual * t.iono_model_m, 1e-3 * m.sigma_ionosphere_m);
      EXPECT_EQ(m.ionosphere_tau_s, go.iono_tau_s);
      ++compared;
    }
    zenith_max = std::max(zenith_max, std::fabs(zenith));
    ++epochs;
  }
  EXPECT_GT(epochs, 15);
  EXPECT_GT(compared, 15 * 8);
  EXPECT_GT(zenith_max, 0.0);  // the residual was simulated
}

// The C/N0 term of the white code noise: with c > 0, each pseudorange's σ² is
// a² + b²/sin²el + c·10^(−C/N0/10) with the C/N0 of the code's S observable in the epoch, the
// elevation recomputed here from the receiver and the satellite (inflations off: the white
// part alone); recordedReceiverNoise() states the documented u-blox-class numbers.
TEST(GnssErrorModel, WhiteCodeNoiseAddsTheCn0TermOfTheCodesSObservable) {
  sim::SimulationOptions o;
  o.duration_s = 5.0;
  o.simulate_camera = false;
  const sim::SimulationResult r = sim::runSimulation(o);
  const estimator::GnssNoiseOptions go = [] {
    estimator::GnssNoiseOptions x = estimator::recordedReceiverNoise();
    x.correlated_inflation = 0.0;
    x.atmosphere_inflation = 0.0;
    return x;
  }();
  EXPECT_DOUBLE_EQ(go.code_cn0_coefficient_m2hz, 7900.0);
  EXPECT_DOUBLE_EQ(go.code_sigma_a_m, 0.3);
  EXPECT_DOUBLE_EQ(go.elevation_mask_deg, 15.0);
  const estimator::GnssMeasurementBuilder builder(r.nav, r.gnss.header, go);
  int compared = 0;
  double cn0_share_max = 0.0;
  for (const sim::GnssEpochSim& ep : r.gnss.epochs) {
    for (const auto& m : builder.build(ep.epoch, ep.antenna_ecef)) {
      const gnss::SatelliteObservation* so = ep.epoch.find(gnss::SatelliteId::fromIndex(m.sat_id));
      ASSERT_NE(so, nullptr);
      double cn0 = 0.0;
      for (const auto& [code, v] : so->values)
        if (code[0] == 'S') cn0 = v.value;
      ASSERT_GT(cn0, 10.0);
      const double el = gnss::elevationAzimuth(ep.antenna_ecef, m.sat_pos_ecef_m).elevation;
      const double s2 = 0.09 + 0.09 / std::pow(std::sin(el), 2) + 7900.0 * std::pow(10.0, -cn0 / 10.0);
      EXPECT_NEAR(m.sigma_pseudorange_m * m.sigma_pseudorange_m, s2, 1e-6 * s2);
      cn0_share_max = std::max(cn0_share_max, 7900.0 * std::pow(10.0, -cn0 / 10.0) / s2);
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(cn0_share_max, 0.1);  // the term is not negligible on these satellites
}

// The C/N0 mask: the builder with cn0_mask_dbhz keeps exactly the pseudoranges of the builder
// without it whose code's S observable is at or above the mask (counted here from the epoch's
// S values); recordedReceiverNoise() states 35 dB-Hz and a multipath τ of 60 s.
TEST(GnssErrorModel, Cn0MaskDropsThePseudorangesBelowIt) {
  sim::SimulationOptions o;
  o.duration_s = 5.0;
  o.simulate_camera = false;
  const sim::SimulationResult r = sim::runSimulation(o);
  EXPECT_DOUBLE_EQ(estimator::recordedReceiverNoise().cn0_mask_dbhz, 35.0);
  EXPECT_DOUBLE_EQ(estimator::recordedReceiverNoise().multipath_tau_s, 60.0);
  const estimator::GnssNoiseOptions no_mask;
  const estimator::GnssMeasurementBuilder all(r.nav, r.gnss.header, no_mask);
  int kept = 0, expected = 0, dropped = 0;
  for (const sim::GnssEpochSim& ep : r.gnss.epochs) {
    // The epoch's median C/N0 as the mask, so that both sides of it are met.
    std::vector<double> cn0s;
    for (const auto& m : all.build(ep.epoch, ep.antenna_ecef))
      for (const auto& [code, v] : ep.epoch.find(gnss::SatelliteId::fromIndex(m.sat_id))->values)
        if (code[0] == 'S') cn0s.push_back(v.value);
    ASSERT_FALSE(cn0s.empty());
    std::vector<double> sorted = cn0s;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    estimator::GnssNoiseOptions masked;
    masked.cn0_mask_dbhz = sorted[sorted.size() / 2];
    for (double c : cn0s) (c >= masked.cn0_mask_dbhz ? expected : dropped) += 1;
    const estimator::GnssMeasurementBuilder builder(r.nav, r.gnss.header, masked);
    kept += static_cast<int>(builder.build(ep.epoch, ep.antenna_ecef).size());
  }
  EXPECT_EQ(kept, expected);
  EXPECT_GT(dropped, 20);
}
