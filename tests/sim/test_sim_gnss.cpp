// GNSS: the pseudorange minus an independent recomputation of the geometric range (own
// transmission-time iteration, own Sagnac term) and of the modelled terms (receiver clock truth,
// broadcast satellite clock, group delay, Saastamoinen, Klobuchar) leaves exactly the configured
// noise: white (mean, σ, no correlation), multipath and ionosphere residual (mean, σ and
// correlation time within 10 %); the constellation is plausible (satellites per system, PDOP);
// the RINEX files read back with the gnss readers without loss; RTKLIB's SPP on the files lands
// on the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <map>
#include <numbers>

#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/ionosphere.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/satellite_state.h"
#include "imgiv/gnss/signal.h"
#include "imgiv/gnss/troposphere.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/sim/synthetic_constellation.h"
#include "rtklib_options.h"
#include "sim_test_support.h"

namespace imgiv::sim {
namespace {
using gnss::GnssSystem;
constexpr double kC = 299792458.0;

int sysIndex(GnssSystem s) {
  return s == GnssSystem::kGps ? 0 : s == GnssSystem::kGlonass ? 1 : s == GnssSystem::kGalileo ? 2 : 3;
}

SimulationResult runGnss(double duration, const GnssNoiseModel& noise, std::uint64_t seed = 1) {
  SimulationOptions o;
  o.duration_s = duration;
  o.simulate_camera = false;
  o.gnss_noise = noise;
  o.seed = seed;
  return runSimulation(o);
}

// Residual of every observation, per satellite and in time order: P - modelled, and the
// elevation and model delays (for normalization).
struct Residual {
  double t_s, r_m, el, iono_model;
};
std::map<gnss::SatelliteId, std::vector<Residual>> residuals(const SimulationResult& r) {
  const Eigen::Vector3d o_ecef = geodesy::geodeticToEcef(r.origin);
  const Eigen::Matrix3d R_ne = geodesy::rotationEcefToEnu(r.origin);
  const auto& nm = *r.options.gnss_noise;
  const gnss::KlobucharCoefficients klob = *r.nav.gps_klobuchar;
  std::map<gnss::SatelliteId, std::vector<Residual>> out;
  for (const auto& ep : r.gnss.epochs) {
    const double b = ep.clock_bias_s;  // receiver clock truth
    const gnss::GnssTime t_R = ep.epoch.time - b;
    const TrajectoryState st = r.trajectory->evaluate(std::clamp(ep.t_s - b, 0.0, r.options.duration_s));
    const Eigen::Vector3d rx = o_ecef + R_ne.transpose() * st.p_w;
    const geodesy::Geodetic g = geodesy::ecefToGeodetic(rx);
    for (const auto& so : ep.epoch.satellites) {
      const std::string code = so.sat.system == GnssSystem::kBeidou ? "2I" : "1C";
      const double P = so.find("C" + code)->value;
      const gnss::SelectedEphemeris sel = r.nav.select(so.sat, t_R);
      EXPECT_TRUE(sel);
      auto state = [&](const gnss::GnssTime& t) {
        return sel.kepler ? gnss::computeSatelliteState(*sel.kepler, t) : gnss::computeSatelliteState(*sel.glonass, t);
      };
      // Light time: τ = |r_s(t_R - τ) - r_R| / c, with the Earth's rotation during τ as the
      // first-order Sagnac term ω_e (x_s y_r - y_s x_r) / c.
      double tau = 0.07, range = 0;
      gnss::SatelliteState ss;
      for (int i = 0; i < 8; ++i) {
        ss = state(t_R - tau);
        const Eigen::Vector3d& s = ss.position_m;
        range = (s - rx).norm() + 7.2921151467e-5 * (s.x() * rx.y() - s.y() * rx.x()) / kC;
        tau = range / kC;
      }
      const auto azel = gnss::elevationAzimuth(rx, ss.position_m);
      const int ch = sel.glonass ? sel.glonass->frequency_channel : 0;
      const double f = gnss::carrierFrequency(so.sat.system, code[0], ch);
      const double T = nm.use_troposphere ? gnss::saastamoinenDelay(g, azel.elevation) : 0.0;
      const double I = nm.use_ionosphere ? gnss::klobucharDelay(klob, t_R - tau, g, azel, f) : 0.0;
      const double tgd = sel.kepler ? gnss::groupDelayMeters(*sel.kepler, "C" + code) : 0.0;
      const double modelled = range + kC * (b + r.gnss.isb_s[sysIndex(so.sat.system)]) - kC * ss.clock_bias_s + tgd + T + I;
      out[so.sat].push_back({ep.t_s, P - modelled, azel.elevation, I});
    }
  }
  return out;
}

// Splits each satellite's residuals into runs of consecutive epochs.
std::vector<std::vector<double>> contiguous(const std::map<gnss::SatelliteId, std::vector<Residual>>& res, double dt,
                                            const std::function<double(const Residual&)>& value) {
  std::vector<std::vector<double>> series;
  for (const auto& [sat, v] : res) {
    std::vector<double> cur;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i > 0 && std::abs(v[i].t_s - v[i - 1].t_s - dt) > 1e-6) {
        series.push_back(std::move(cur));
        cur.clear();
      }
      cur.push_back(value(v[i]));
    }
    series.push_back(std::move(cur));
  }
  return series;
}

TEST(SimGnss, NoiseFreePseudorangesMatchAnIndependentRecomputationToAMillimetre) {
  const SimulationResult r = runGnss(120.0, GnssNoiseModel::noiseFree());
  double max_abs = 0;
  std::size_t n = 0;
  for (const auto& [sat, v] : residuals(r))
    for (const auto& x : v) {
      max_abs = std::max(max_abs, std::abs(x.r_m));
      ++n;
    }
  EXPECT_GT(n, 30000u);
  EXPECT_LT(max_abs, 1.5e-3);  // F14.3 rounding (0.5 mm) and the light-time delay terms
  std::cout << "noise-free |P - recomputed| max " << max_abs << " m over " << n << " observations\n";
}

TEST(SimGnss, NoiseFreeDopplerIsTheRangeRate) {
  const SimulationResult r = runGnss(30.0, GnssNoiseModel::noiseFree());
  // -λ D against the five-point derivative of the noise-free pseudorange (step 0.1 s, error
  // h⁴ f⁽⁵⁾/30: negligible even with the 1.8 Hz bounce of the walk).
  std::map<gnss::SatelliteId, std::vector<std::pair<double, double>>> pr, rr;
  for (const auto& ep : r.gnss.epochs)
    for (std::size_t i = 0; i < ep.epoch.satellites.size(); ++i) {
      const auto& so = ep.epoch.satellites[i];
      const std::string code = so.sat.system == GnssSystem::kBeidou ? "2I" : "1C";
      pr[so.sat].push_back({ep.t_s, so.find("C" + code)->value});
      rr[so.sat].push_back({ep.t_s, -ep.truth[i].wavelength_m * so.find("D" + code)->value});
    }
  double max_err = 0;
  std::size_t n = 0;
  for (const auto& [sat, v] : pr)
    for (std::size_t i = 2; i + 2 < v.size(); ++i) {
      if (std::abs(v[i + 2].first - v[i - 2].first - 0.4) > 1e-9) continue;
      const double num = (-v[i + 2].second + 8 * v[i + 1].second - 8 * v[i - 1].second + v[i - 2].second) / 1.2;
      max_err = std::max(max_err, std::abs(num - rr.at(sat)[i].second));
      ++n;
    }
  EXPECT_GT(n, 5000u);
  EXPECT_LT(max_err, 0.02);  // the 1 mm rounding of P: at most 18 × 0.5 mm / 1.2 s
}

TEST(SimGnss, WhiteCodeNoiseHasTheConfiguredElevationDependentSigma) {
  GnssNoiseModel nm = GnssNoiseModel::noiseFree();
  const GnssNoiseModel def;
  nm.code_sigma_a_m = def.code_sigma_a_m;
  nm.code_sigma_b_m = def.code_sigma_b_m;
  const SimulationResult r = runGnss(120.0, nm);
  const auto series = contiguous(residuals(r), 0.1, [&](const Residual& x) {
    const double s = std::sin(x.el);
    return x.r_m / std::sqrt(nm.code_sigma_a_m * nm.code_sigma_a_m + nm.code_sigma_b_m * nm.code_sigma_b_m / (s * s));
  });
  const auto st = testing::seriesStats(series);
  std::cout << "white code noise, normalized: mean " << st.mean << " sigma " << st.sigma << " lag-1 " << st.lag1
            << " (n " << st.n << ")\n";
  EXPECT_LT(std::abs(st.mean), 0.1);
  EXPECT_NEAR(st.sigma, 1.0, 0.1);
  EXPECT_LT(std::abs(st.lag1), 0.02);
}

TEST(SimGnss, MultipathIsGaussMarkovWithTheConfiguredSigmaAndCorrelationTime) {
  GnssNoiseModel nm = GnssNoiseModel::noiseFree();
  const GnssNoiseModel def;
  nm.multipath_sigma_m = def.multipath_sigma_m;
  nm.multipath_correlation_s = def.multipath_correlation_s;
  const SimulationResult r = runGnss(1200.0, nm);
  const auto series = contiguous(residuals(r), 0.1, [&](const Residual& x) {
    return x.r_m * std::sin(x.el) / nm.multipath_sigma_m;  // the unit-variance process
  });
  const auto st = testing::seriesStats(series);
  const double tau = -0.1 / std::log(st.lag1);
  std::cout << "multipath, normalized: mean " << st.mean << " sigma " << st.sigma << " correlation time " << tau
            << " s (configured " << nm.multipath_correlation_s << " s, n " << st.n << ")\n";
  EXPECT_LT(std::abs(st.mean), 0.1);
  EXPECT_NEAR(st.sigma, 1.0, 0.1);
  EXPECT_NEAR(tau / nm.multipath_correlation_s, 1.0, 0.1);
}

TEST(SimGnss, IonosphereResidualIsAGaussMarkovFractionOfTheModel) {
  GnssNoiseModel nm = GnssNoiseModel::noiseFree();
  nm.iono_relative_residual = 0.15;
  nm.iono_correlation_s = 5.0;  // short, so that 400 s hold thousands of correlation times
  const SimulationResult r = runGnss(400.0, nm);
  const auto series = contiguous(residuals(r), 0.1, [&](const Residual& x) {
    return x.r_m / (nm.iono_relative_residual * x.iono_model);
  });
  const auto st = testing::seriesStats(series);
  const double tau = -0.1 / std::log(st.lag1);
  std::cout << "ionosphere residual, normalized: mean " << st.mean << " sigma " << st.sigma << " correlation time "
            << tau << " s (configured " << nm.iono_correlation_s << " s)\n";
  EXPECT_LT(std::abs(st.mean), 0.1);
  EXPECT_NEAR(st.sigma, 1.0, 0.1);
  EXPECT_NEAR(tau / nm.iono_correlation_s, 1.0, 0.1);
}

TEST(SimGnss, ConstellationIsPlausibleAroundHongKong) {
  GnssNoiseModel nm;
  nm.rate_hz = 1.0;
  const SimulationResult r = runGnss(1500.0, nm);
  const Eigen::Vector3d o_ecef = geodesy::geodeticToEcef(r.origin);
  const Eigen::Matrix3d R_ne = geodesy::rotationEcefToEnu(r.origin);
  double sum[4] = {0, 0, 0, 0};
  int mn[4] = {1000, 1000, 1000, 1000}, mx[4] = {0, 0, 0, 0};
  double pdop_min = 1e9, pdop_max = 0, pdop_sum = 0;
  for (const auto& ep : r.gnss.epochs) {
    int cnt[4] = {0, 0, 0, 0};
    Eigen::MatrixXd G(ep.truth.size(), 7);
    G.setZero();
    for (std::size_t i = 0; i < ep.truth.size(); ++i) {
      const auto& tr = ep.truth[i];
      const int s = sysIndex(tr.sat.system);
      ++cnt[s];
      const Eigen::Vector3d los = R_ne * (tr.sat_position_ecef - ep.antenna_ecef).normalized();
      G.block<1, 3>(i, 0) = -los.transpose();
      G(i, 3 + s) = 1.0;
      EXPECT_GE(tr.elevation_rad, 10.0 * std::numbers::pi / 180 - 1e-9);
    }
    for (int s = 0; s < 4; ++s) {
      sum[s] += cnt[s];
      mn[s] = std::min(mn[s], cnt[s]);
      mx[s] = std::max(mx[s], cnt[s]);
    }
    const Eigen::MatrixXd Q = (G.transpose() * G).inverse();
    const double pdop = std::sqrt(Q(0, 0) + Q(1, 1) + Q(2, 2));
    pdop_min = std::min(pdop_min, pdop);
    pdop_max = std::max(pdop_max, pdop);
    pdop_sum += pdop;
    (void)o_ecef;
  }
  const double n = static_cast<double>(r.gnss.epochs.size());
  const char* names[4] = {"GPS", "GLONASS", "Galileo", "BeiDou"};
  for (int s = 0; s < 4; ++s)
    std::cout << names[s] << ": mean " << sum[s] / n << " min " << mn[s] << " max " << mx[s] << "\n";
  std::cout << "PDOP: min " << pdop_min << " mean " << pdop_sum / n << " max " << pdop_max << "\n";
  // Open sky near 22° N with 10° mask and the stands blocking the low north: GPS 6-12,
  // GLONASS 4-10, Galileo 4-10, BeiDou (GEO + IGSO + MEO over Asia) 10-22.
  EXPECT_GE(mn[0], 4);
  EXPECT_GE(mn[1], 2);
  EXPECT_GE(mn[2], 2);
  EXPECT_GE(mn[3], 6);
  EXPECT_GT(sum[0] / n, 6.0);
  EXPECT_LT(sum[0] / n, 13.0);
  EXPECT_GT(sum[1] / n, 3.5);
  EXPECT_LT(sum[1] / n, 11.0);
  EXPECT_GT(sum[2] / n, 3.5);
  EXPECT_LT(sum[2] / n, 11.0);
  EXPECT_GT(sum[3] / n, 9.0);
  EXPECT_LT(sum[3] / n, 24.0);
  EXPECT_GT(pdop_min, 0.5);
  EXPECT_LT(pdop_max, 3.0);
}

TEST(SimGnss, BeidouGeoStaysPutAndIgsoCrossesNear118East) {
  const gnss::GnssTime t0 = gnss::GnssTime::fromCalendar(2021, 3, 15, 3, 0, 0.0);
  const gnss::NavigationData nav = makeSyntheticConstellation(t0, 3600.0, 1);
  const double geo_lon[5] = {140.0, 80.0, 110.5, 160.0, 58.75};
  for (int prn = 1; prn <= 5; ++prn)
    for (double dt = 0; dt <= 3600; dt += 600) {
      const auto st = gnss::computeSatelliteState(nav, {GnssSystem::kBeidou, prn}, t0 + dt);
      ASSERT_TRUE(st);
      const geodesy::Geodetic g = geodesy::ecefToGeodetic(st->position_m);
      EXPECT_NEAR(g.longitude_rad * 180 / std::numbers::pi, geo_lon[prn - 1], 0.05) << "C0" << prn;
      EXPECT_NEAR(g.latitude_rad * 180 / std::numbers::pi, 0.0, 0.05) << "C0" << prn;
      EXPECT_NEAR(g.height_m, 35786e3, 20e3);
    }
  // IGSO C06: over a day its ground track crosses the equator near 118° E.
  double best = 1e9, lon_at = 0;
  std::optional<double> prev_lat;
  // The orbit of one record (Keplerian, no perturbation but the nodal rate) over a full day.
  const auto& recs = nav.kepler().at({GnssSystem::kBeidou, 6});
  for (double dt = 0; dt <= 86400; dt += 60) {
    const auto st = gnss::computeSatelliteState(recs.front(), t0 + dt);
    const geodesy::Geodetic g = geodesy::ecefToGeodetic(st.position_m);
    if (prev_lat && *prev_lat < 0 && g.latitude_rad >= 0) {
      best = std::min(best, std::abs(g.longitude_rad * 180 / std::numbers::pi - 118.0));
      lon_at = g.longitude_rad * 180 / std::numbers::pi;
    }
    prev_lat = g.latitude_rad;
  }
  EXPECT_LT(best, 3.0) << "ascending node at " << lon_at;
}

TEST(SimGnss, RinexFilesReadBackWithoutLoss) {
  const SimulationResult r = runGnss(20.0, GnssNoiseModel{});
  const auto dir = testing::scratchDir("rinex");
  writeDataset(r, dir.string());
  const gnss::ObservationData obs = gnss::readRinexObservation((dir / "gnss/obs.rnx").string());
  ASSERT_EQ(obs.epochs.size(), r.gnss.epochs.size());
  std::size_t values = 0;
  for (std::size_t k = 0; k < obs.epochs.size(); ++k) {
    const auto& a = obs.epochs[k];
    const auto& b = r.gnss.epochs[k].epoch;
    EXPECT_LT(std::abs(a.time - b.time), 1e-9);
    ASSERT_EQ(a.satellites.size(), b.satellites.size());
    for (const auto& sb : b.satellites) {
      const auto* sa = a.find(sb.sat);
      ASSERT_NE(sa, nullptr) << sb.sat.toString();
      for (const auto& [code, v] : sb.values) {
        const auto* va = sa->find(code);
        ASSERT_NE(va, nullptr) << code;
        EXPECT_NEAR(va->value, v.value, 1e-9) << sb.sat.toString() << " " << code;
        ++values;
      }
    }
  }
  EXPECT_GT(values, 5000u);
  EXPECT_EQ(obs.header.glonass_slots.size(), 24u);
  EXPECT_NEAR(obs.header.interval_s, 0.1, 1e-9);
  const gnss::NavigationData nav = gnss::readRinexNavigation((dir / "gnss/nav.rnx").string());
  ASSERT_EQ(nav.kepler().size(), r.nav.kepler().size());
  ASSERT_EQ(nav.glonass().size(), r.nav.glonass().size());
  ASSERT_TRUE(nav.gps_klobuchar);
  // Orbits and clocks from the file's records equal those the simulation used.
  const gnss::GnssTime t = r.options.start + 600.0;
  for (const auto& [sat, list] : r.nav.kepler()) {
    const auto a = gnss::computeSatelliteState(r.nav, sat, t), b = gnss::computeSatelliteState(nav, sat, t);
    ASSERT_TRUE(a && b) << sat.toString();
    EXPECT_LT((a->position_m - b->position_m).norm(), 1e-4) << sat.toString();
    EXPECT_NEAR(a->clock_bias_s, b->clock_bias_s, 1e-15) << sat.toString();
  }
  for (const auto& [sat, list] : r.nav.glonass()) {
    const auto a = gnss::computeSatelliteState(r.nav, sat, t), b = gnss::computeSatelliteState(nav, sat, t);
    ASSERT_TRUE(a && b) << sat.toString();
    EXPECT_LT((a->position_m - b->position_m).norm(), 1e-3) << sat.toString();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::sim

namespace imgiv::sim {
namespace {

// RTKLIB (a peer implementation) positions the simulated receiver from obs.rnx + nav.rnx.
std::vector<double> rtklibHorizontalErrors(const SimulationResult& r, const std::filesystem::path& dir) {
  writeDataset(r, dir.string());
  const std::string conf = imgiv::testing::writeRtklibOptions(dir, 45, 10.0, "out-solformat      =xyz\n");
  const auto pos = dir / "spp.pos";
  const std::string cmd = "rnx2rtkp -k " + conf + " -o " + pos.string() + " " + (dir / "gnss/obs.rnx").string() +
                          " " + (dir / "gnss/nav.rnx").string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  const Eigen::Vector3d o_ecef = geodesy::geodeticToEcef(r.origin);
  const Eigen::Matrix3d R_ne = geodesy::rotationEcefToEnu(r.origin);
  std::ifstream in(pos);
  std::string line;
  std::vector<double> errs;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    int week;
    double tow, x, y, z;
    ss >> week >> tow >> x >> y >> z;
    const double t_s = gnss::GnssTime::fromWeekTow(week, tow) - r.options.start;
    const Eigen::Vector3d enu = R_ne * (Eigen::Vector3d(x, y, z) - o_ecef);
    const TrajectoryState st = r.trajectory->evaluate(std::clamp(t_s, 0.0, r.options.duration_s));
    errs.push_back((enu - st.p_w).head<2>().norm());
  }
  return errs;
}

bool haveRtklib() { return std::system("command -v rnx2rtkp > /dev/null 2>&1") == 0; }

TEST(SimGnssPeer, RtklibSppOnTheNoiseFreeFilesLandsOnTheTruth) {
  if (!haveRtklib()) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) is not installed";
  const SimulationResult r = runGnss(30.0, GnssNoiseModel::noiseFree());
  const auto dir = testing::scratchDir("rtklib_noise_free");
  const auto errs = rtklibHorizontalErrors(r, dir);
  ASSERT_GT(errs.size(), 250u);
  double mx = 0;
  for (double e : errs) mx = std::max(mx, e);
  std::cout << "RTKLIB SPP, noise-free data: max horizontal error " << mx << " m over " << errs.size() << " epochs\n";
  EXPECT_LT(mx, 0.02);
  std::filesystem::remove_all(dir);
}

TEST(SimGnssPeer, RtklibSppOnTheDefaultFilesHasMetreLevelErrors) {
  if (!haveRtklib()) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) is not installed";
  const SimulationResult r = runGnss(60.0, GnssNoiseModel{});
  const auto dir = testing::scratchDir("rtklib_default");
  const auto errs = rtklibHorizontalErrors(r, dir);
  ASSERT_GT(errs.size(), 550u);
  double s2 = 0;
  for (double e : errs) s2 += e * e;
  const double hrms = std::sqrt(s2 / errs.size());
  std::cout << "RTKLIB SPP, default noise: horizontal RMS " << hrms << " m\n";
  EXPECT_GT(hrms, 0.05);
  EXPECT_LT(hrms, 3.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imgiv::sim
