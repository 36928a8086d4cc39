#include "imgiv/sim/gnss_simulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "imgiv/gnss/ionosphere.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/satellite_state.h"
#include "imgiv/gnss/signal.h"
#include "imgiv/gnss/troposphere.h"
#include "imgiv/sim/random.h"

namespace imgiv::sim {
namespace {
using gnss::GnssSystem;
constexpr double kC = geodesy::kSpeedOfLight;

int systemIndex(GnssSystem s) {
  switch (s) {
    case GnssSystem::kGps: return 0;
    case GnssSystem::kGlonass: return 1;
    case GnssSystem::kGalileo: return 2;
    case GnssSystem::kBeidou: return 3;
    default: return -1;
  }
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

struct SatelliteProcess {
  gnss::SatelliteId sat;
  double multipath_unit = 0;  // GM state, unit variance
  double iono_unit = 0;       // GM state, unit variance
  double tau = 0.075;         // last signal travel time (warm start of the iteration)
  double delays = 0.0;        // last atmospheric delays (m)
  int skip_until_epoch = -1;  // well below the horizon: not looked at again before this epoch
};
}  // namespace

GnssNoiseModel GnssNoiseModel::noiseFree() {
  GnssNoiseModel m;
  m.code_sigma_a_m = m.code_sigma_b_m = 0;
  m.multipath_sigma_m = 0;
  m.doppler_sigma_a_mps = m.doppler_sigma_b_mps = 0;
  m.tropo_zenith_residual_m = 0;
  m.iono_relative_residual = 0;
  m.cn0_sigma_dbhz = 0;
  m.clock_q_bias = m.clock_q_drift = 0;
  return m;
}

const char* gnssSignalCode(GnssSystem system) { return system == GnssSystem::kBeidou ? "2I" : "1C"; }

GnssSimulation simulateGnss(const GnssSimulationInput& in) {
  if (!in.trajectory || !in.nav) throw std::invalid_argument("simulateGnss: trajectory and navigation data are required");
  const GnssNoiseModel& nm = in.noise;
  const double dt = 1.0 / nm.rate_hz;
  const double duration = in.trajectory->duration();
  const auto n_epochs = static_cast<int>(std::floor(duration * nm.rate_hz + 1e-9)) + 1;

  const Eigen::Vector3d origin_ecef = geodesy::geodeticToEcef(in.origin);
  const Eigen::Matrix3d R_enu_ecef = geodesy::rotationEcefToEnu(in.origin);  // v_enu = R v_ecef
  const Eigen::Matrix3d R_ecef_enu = R_enu_ecef.transpose();
  const double mask = nm.elevation_mask_deg * std::numbers::pi / 180.0;
  const gnss::KlobucharCoefficients klob = in.nav->gps_klobuchar.value_or(gnss::KlobucharCoefficients{});

  std::vector<SatelliteProcess> sats;
  for (const auto& [sat, list] : in.nav->kepler())
    if (systemIndex(sat.system) >= 0) sats.push_back({sat});
  for (const auto& [sat, list] : in.nav->glonass()) sats.push_back({sat});
  std::sort(sats.begin(), sats.end(), [](const auto& a, const auto& b) { return a.sat < b.sat; });

  Rng rng = makeRng(in.seed, RngStream::kGnssNoise);
  Rng rng_clock = makeRng(in.seed, RngStream::kGnssClock);
  for (auto& s : sats) {
    s.multipath_unit = rng.gaussian();
    s.iono_unit = rng.gaussian();
  }
  GnssSimulation out;
  for (int k = 1; k < 4; ++k) out.isb_s[k] = nm.isb_sigma_s[k] * rng_clock.gaussian();
  double clk_bias = rng_clock.uniform(-1.0, 1.0) * nm.clock_bias0_max_s;
  double clk_drift = rng_clock.uniform(-1.0, 1.0) * nm.clock_drift0_max_sps;
  double tropo_unit = rng_clock.gaussian();

  const double phi_mp = std::exp(-dt / nm.multipath_correlation_s);
  const double phi_io = std::exp(-dt / nm.iono_correlation_s);
  const double phi_tr = std::exp(-dt / nm.tropo_correlation_s);
  const double q_mp = std::sqrt(1 - phi_mp * phi_mp), q_io = std::sqrt(1 - phi_io * phi_io),
               q_tr = std::sqrt(1 - phi_tr * phi_tr);

  // Header.
  gnss::ObservationHeader& h = out.header;
  h.version = 3.04;
  h.file_system = 'M';
  h.program = "imgiv simulate";
  h.run_by = "imgiv";
  h.marker_name = "SPORTS-FIELD-SIM";
  h.marker_type = "NON_GEODETIC";
  h.observer = "imgiv";
  h.agency = "imgiv";
  h.receiver_number = "SIM";
  h.receiver_type = "UBLOX ZED-F9P (SIMULATED)";
  h.receiver_version = "1.0";
  h.antenna_number = "SIM";
  h.antenna_type = "HANDHELD PATCH";
  h.signal_strength_unit = "DBHZ";
  h.interval_s = dt;
  h.leap_seconds = gnss::leapSecondsAt(in.start);
  for (GnssSystem s : {GnssSystem::kGps, GnssSystem::kGlonass, GnssSystem::kGalileo, GnssSystem::kBeidou}) {
    const std::string code = gnssSignalCode(s);
    h.obs_types[s] = {"C" + code, "D" + code, "S" + code};
  }
  for (const auto& [sat, list] : in.nav->glonass())
    if (!list.empty()) h.glonass_slots[sat.prn] = list.front().frequency_channel;
  h.comments.push_back("Simulated by imgiv (sim/): sports-field scenario");

  out.epochs.reserve(n_epochs);
  for (int k = 0; k < n_epochs; ++k) {
    if (k > 0) {  // receiver clock: two-state random walk over dt
      clk_bias += clk_drift * dt + std::sqrt(nm.clock_q_bias * dt) * rng_clock.gaussian();
      clk_drift += std::sqrt(nm.clock_q_drift * dt) * rng_clock.gaussian();
      tropo_unit = phi_tr * tropo_unit + q_tr * rng_clock.gaussian();
    }
    const double t_tag_s = k * dt;
    const gnss::GnssTime tag = in.start + t_tag_s;
    const double t_R_s = std::clamp(t_tag_s - clk_bias, 0.0, duration);
    const gnss::GnssTime t_R = tag - clk_bias;
    const TrajectoryState st = in.trajectory->evaluate(t_R_s);
    const Eigen::Vector3d p_ant_w = st.p_w + st.R_wb * in.lever_arm_b;
    const Eigen::Vector3d v_ant_w = st.v_w + st.R_wb * st.omega_b.cross(in.lever_arm_b);
    const Eigen::Vector3d r_rx = origin_ecef + R_ecef_enu * p_ant_w;
    const Eigen::Vector3d v_rx = R_ecef_enu * v_ant_w;
    const geodesy::Geodetic geo_rx = geodesy::ecefToGeodetic(r_rx);

    GnssEpochSim ep;
    ep.t_s = t_tag_s;
    ep.clock_bias_s = clk_bias;
    ep.clock_drift_sps = clk_drift;
    ep.antenna_ecef = r_rx;
    ep.epoch.time = tag;
    ep.epoch.flag = 0;

    for (auto& sp : sats) {
      // Random draws for every satellite at every epoch, visible or not: a stable stream.
      sp.multipath_unit = phi_mp * sp.multipath_unit + q_mp * rng.gaussian();
      sp.iono_unit = phi_io * sp.iono_unit + q_io * rng.gaussian();
      const double xi_code = rng.gaussian(), xi_dopp = rng.gaussian(), xi_cn0 = rng.gaussian();

      if (k < sp.skip_until_epoch) continue;
      const gnss::SelectedEphemeris sel = in.nav->select(sp.sat, t_R);
      if (!sel) continue;
      auto stateAt = [&](const gnss::GnssTime& t) {
        return sel.kepler ? gnss::computeSatelliteState(*sel.kepler, t) : gnss::computeSatelliteState(*sel.glonass, t);
      };
      // Transmission time: warm start from the previous epoch, then iterate with the delays.
      double tau = sp.tau;
      gnss::SatelliteState ss = stateAt(t_R - tau);
      double rho = gnss::geometricRange(ss.position_m, r_rx);
      const gnss::ElevationAzimuth azel0 = gnss::elevationAzimuth(r_rx, ss.position_m);
      if (azel0.elevation < mask - 0.035) {
        // Elevation changes by less than 0.01°/s: more than 2° below the mask, skip 1 s.
        sp.tau = 0.075;
        if (azel0.elevation < mask - 0.035) sp.skip_until_epoch = k + static_cast<int>(nm.rate_hz);
        continue;
      }
      double delays = sp.delays;
      double trop_model = 0, iono_model = 0, trop_res = 0, iono_res = 0;
      gnss::ElevationAzimuth azel = azel0;
      const int sidx = systemIndex(sp.sat.system);
      const int channel = sel.glonass ? sel.glonass->frequency_channel : 0;
      const std::string code = gnssSignalCode(sp.sat.system);
      const double freq = gnss::carrierFrequency(sp.sat.system, code[0], channel);
      for (int it = 0; it < 6; ++it) {
        const double tau_new = (rho + delays) / kC;
        if (std::abs(tau_new - tau) < 1e-12 && it > 0) break;
        tau = tau_new;
        ss = stateAt(t_R - tau);
        Eigen::Vector3d los;
        rho = gnss::geometricRange(ss.position_m, r_rx, &los);
        azel = gnss::elevationAzimuth(r_rx, ss.position_m);
        const double sin_el = std::max(std::sin(azel.elevation), 0.05);
        trop_model = nm.use_troposphere ? gnss::saastamoinenDelay(geo_rx, azel.elevation) : 0.0;
        trop_res = nm.use_troposphere ? nm.tropo_zenith_residual_m * tropo_unit / sin_el : 0.0;
        iono_model = nm.use_ionosphere ? gnss::klobucharDelay(klob, t_R - tau, geo_rx, azel, freq) : 0.0;
        iono_res = iono_model * nm.iono_relative_residual * sp.iono_unit;
        delays = trop_model + trop_res + iono_model + iono_res;
      }
      sp.tau = tau;
      sp.delays = delays;
      if (azel.elevation < mask) continue;
      const Eigen::Vector3d los_ecef = (ss.position_m - r_rx).normalized();
      if (in.scene && in.scene->rayBlocked(p_ant_w, R_enu_ecef * los_ecef)) {
        ++out.blocked_observations;
        continue;
      }

      const double sin_el = std::sin(azel.elevation);
      GnssObservationTruth tr;
      tr.sat = sp.sat;
      tr.elevation_rad = azel.elevation;
      tr.azimuth_rad = azel.azimuth;
      tr.geometric_range_m = rho;
      tr.receiver_clock_m = kC * (clk_bias + out.isb_s[sidx]);
      tr.satellite_clock_m = kC * ss.clock_bias_s;
      tr.group_delay_m = sel.kepler ? gnss::groupDelayMeters(*sel.kepler, "C" + code) : 0.0;
      tr.tropo_model_m = trop_model;
      tr.tropo_residual_m = trop_res;
      tr.iono_model_m = iono_model;
      tr.iono_residual_m = iono_res;
      tr.multipath_m = nm.multipath_sigma_m / sin_el * sp.multipath_unit;
      tr.white_m = std::sqrt(nm.code_sigma_a_m * nm.code_sigma_a_m +
                             nm.code_sigma_b_m * nm.code_sigma_b_m / (sin_el * sin_el)) * xi_code;
      tr.sat_position_ecef = ss.position_m;
      tr.wavelength_m = kC / freq;
      // Range rate: LOS projection of the relative velocity, the Sagnac term's rate, clocks.
      const Eigen::Vector3d& ps = ss.position_m;
      const Eigen::Vector3d& vs = ss.velocity_mps;
      const double sagnac_rate = geodesy::kEarthRotationRate / kC *
                                 (vs.x() * r_rx.y() + ps.x() * v_rx.y() - vs.y() * r_rx.x() - ps.y() * v_rx.x());
      tr.range_rate_mps = los_ecef.dot(vs - v_rx) + sagnac_rate + kC * (clk_drift - ss.clock_drift_sps);
      const double pr = tr.geometric_range_m + tr.receiver_clock_m - tr.satellite_clock_m + tr.group_delay_m +
                        tr.tropo_model_m + tr.tropo_residual_m + tr.iono_model_m + tr.iono_residual_m +
                        tr.multipath_m + tr.white_m;
      const double sd = std::sqrt(nm.doppler_sigma_a_mps * nm.doppler_sigma_a_mps +
                                  nm.doppler_sigma_b_mps * nm.doppler_sigma_b_mps / (sin_el * sin_el));
      const double doppler_hz = -(tr.range_rate_mps + sd * xi_dopp) / tr.wavelength_m;
      const double cn0 = nm.cn0_zenith_dbhz - nm.cn0_span_dbhz * (1.0 - sin_el) + nm.cn0_sigma_dbhz * xi_cn0;
      const int ssi = std::clamp(static_cast<int>(cn0 / 6.0), 1, 9);  // RINEX 3.04 5.7

      gnss::SatelliteObservation so;
      so.sat = sp.sat;
      so.values["C" + code] = {round3(pr), 0, ssi};
      so.values["D" + code] = {round3(doppler_hz), 0, ssi};
      so.values["S" + code] = {round3(cn0), 0, 0};
      ep.epoch.satellites.push_back(std::move(so));
      ep.truth.push_back(tr);
    }
    out.epochs.push_back(std::move(ep));
  }
  if (!out.epochs.empty()) {
    h.approx_position_m = out.epochs.front().antenna_ecef;
    h.time_of_first_obs = out.epochs.front().epoch.time;
    h.time_of_last_obs = out.epochs.back().epoch.time;
  }
  return out;
}

std::int64_t applyGnssFault(GnssSimulation* sim, bool doppler,
                            const std::function<double(const gnss::SatelliteId&, double)>& offset_m) {
  std::int64_t n = 0;
  for (auto& ep : sim->epochs) {
    for (std::size_t i = 0; i < ep.epoch.satellites.size(); ++i) {
      auto& so = ep.epoch.satellites[i];
      auto& tr = ep.truth[i];
      const double off = offset_m(so.sat, ep.t_s);
      if (off == 0.0) continue;
      const std::string code = gnssSignalCode(so.sat.system);
      if (doppler) {
        auto& d = so.values["D" + code].value;
        d = round3(d - off / tr.wavelength_m);
      } else {
        auto& p = so.values["C" + code].value;
        p = round3(p + off);
        tr.fault_m += off;
      }
      ++n;
    }
  }
  return n;
}

std::int64_t applyGnssOutage(GnssSimulation* sim, double start_s, double end_s) {
  std::int64_t n = 0;
  for (auto& ep : sim->epochs) {
    if (!(ep.t_s >= start_s && ep.t_s < end_s)) continue;
    n += static_cast<std::int64_t>(ep.epoch.satellites.size());
    ep.epoch.satellites.clear();
    ep.truth.clear();
  }
  return n;
}

}  // namespace imgiv::sim
