#include "imgiv/estimator/gnss_measurement_builder.h"

#include <cmath>
#include <numbers>

#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/pseudorange_corrections.h"
#include "imgiv/gnss/signal.h"

namespace imgiv::estimator {

using gnss::GnssSystem;

GnssNoiseOptions recordedReceiverNoise() {
  GnssNoiseOptions o;
  o.elevation_mask_deg = 15.0;
  o.code_sigma_a_m = 0.3;
  o.code_sigma_b_m = 0.3;
  o.code_cn0_coefficient_m2hz = 7900.0;
  o.cn0_mask_dbhz = 35.0;
  o.multipath_sigma_m = 1.0;
  o.multipath_tau_s = 60.0;
  o.tropo_zenith_sigma_m = 0.3;
  o.tropo_tau_s = 1800.0;
  o.iono_relative_sigma = 0.5;
  o.iono_tau_s = 1800.0;
  o.doppler_sigma_a_mps = 0.1;
  o.doppler_sigma_b_mps = 0.1;
  return o;
}

namespace {
// The C/N0 [dB-Hz] of the code (its S observable), 0 without one.
double codeCn0(const gnss::SatelliteObservation& so, const std::string& code) {
  std::string s_code = code;
  s_code[0] = 'S';
  const gnss::ObservationValue* s = so.find(s_code);
  return s != nullptr && s->value > 0.0 ? s->value : 0.0;
}
// c·10^(−C/N0/10) of the code's C/N0, 0 without one or without the term.
double cn0Variance(double cn0_dbhz, double c) {
  return c > 0.0 && cn0_dbhz > 0.0 ? c * std::pow(10.0, -cn0_dbhz / 10.0) : 0.0;
}
}  // namespace

GnssMeasurementBuilder::GnssMeasurementBuilder(const gnss::NavigationData& nav, const gnss::ObservationHeader& header,
                                               GnssNoiseOptions options)
    : nav_(nav), header_(header), opt_(options) {
  for (const auto& [system, types] : header_.obs_types) {
    if (system != GnssSystem::kGps && system != GnssSystem::kGlonass && system != GnssSystem::kGalileo &&
        system != GnssSystem::kBeidou && system != GnssSystem::kQzss)
      continue;
    const std::string code = gnss::primaryPseudorangeCode(system, types);
    if (!code.empty()) codes_[system] = code;
  }
}

std::vector<factors::SatelliteMeasurement> GnssMeasurementBuilder::build(const gnss::ObservationEpoch& epoch,
                                                                          const Eigen::Vector3d& rx) const {
  std::vector<factors::SatelliteMeasurement> out;
  const geodesy::Geodetic g = geodesy::ecefToGeodetic(rx);
  const gnss::KlobucharCoefficients klob = nav_.gps_klobuchar.value_or(gnss::KlobucharCoefficients{});
  const double mask = opt_.elevation_mask_deg * std::numbers::pi / 180.0;
  for (const auto& so : epoch.satellites) {
    auto cit = codes_.find(so.sat.system);
    if (cit == codes_.end()) continue;
    const std::string& code = cit->second;
    const gnss::ObservationValue* pr = so.find(code);
    if (pr == nullptr || pr->value <= 0.0) continue;
    // Below the C/N0 mask (SPP's rule, gnss/spp.h: a code without C/N0 is kept).
    const double cn0 = codeCn0(so, code);
    if (opt_.cn0_mask_dbhz > 0.0 && cn0 > 0.0 && cn0 < opt_.cn0_mask_dbhz) continue;
    const std::optional<gnss::SatelliteAtTransmission> sat =
        gnss::satelliteAtTransmission(nav_, header_, so.sat, code, epoch.time, pr->value);
    if (!sat) continue;
    // Health is the ephemeris selection's (NavigationData::select, RTKLIB's rule: a QZSS
    // ephemeris's L1C/LEX bit ignored), as for SPP: no second test of st.health here.
    const gnss::SatelliteState& st = sat->state;
    const double freq = sat->frequency_hz;
    const gnss::ElevationAzimuth azel = gnss::elevationAzimuth(rx, st.position_m);
    if (azel.elevation < mask) continue;
    const double sin_el = std::sin(azel.elevation);
    factors::SatelliteMeasurement m;
    m.sat_id = so.sat.toIndex();
    m.system = so.sat.system == GnssSystem::kQzss ? 0 : static_cast<int>(so.sat.system);
    m.t_gps_s = epoch.time.gpsSeconds();
    m.sat_pos_ecef_m = st.position_m;
    m.sat_vel_ecef_mps = st.velocity_mps;
    m.sat_clock_bias_m = geodesy::kSpeedOfLight * st.clock_bias_s;
    m.sat_clock_drift_mps = geodesy::kSpeedOfLight * st.clock_drift_sps;
    // groupDelayMeters is what SPP subtracts from the pseudorange; the factor adds tgd_m to the prediction.
    m.tgd_m = sat->group_delay_m;
    const gnss::AtmosphericDelays atm = gnss::atmosphericDelays(&klob, true, epoch.time, g, azel, freq);
    m.iono_m = atm.ionosphere_m;
    m.tropo_m = atm.troposphere_m;
    m.pseudorange_m = pr->value;
    const double f = so.sat.system == GnssSystem::kGlonass ? opt_.glonass_factor : 1.0;
    const double var_w = opt_.code_sigma_a_m * opt_.code_sigma_a_m +
                         opt_.code_sigma_b_m * opt_.code_sigma_b_m / (sin_el * sin_el) +
                         cn0Variance(cn0, opt_.code_cn0_coefficient_m2hz);
    const double var_mp = opt_.multipath_sigma_m * opt_.multipath_sigma_m / (sin_el * sin_el);
    const double var_atm = opt_.tropo_zenith_sigma_m * opt_.tropo_zenith_sigma_m / (sin_el * sin_el) +
                           std::pow(opt_.iono_relative_sigma * m.iono_m, 2);
    m.sigma_pseudorange_m =
        f * std::sqrt(var_w + opt_.correlated_inflation * var_mp + opt_.atmosphere_inflation * var_atm);
    m.sigma_multipath_m = f * std::sqrt(var_mp);
    m.multipath_tau_s = opt_.multipath_tau_s;
    m.sigma_ionosphere_m = f * opt_.iono_relative_sigma * m.iono_m;
    m.ionosphere_tau_s = opt_.iono_tau_s;
    // The zenith troposphere residual is the receiver's, common to every satellite.
    m.sigma_troposphere_zenith_m = opt_.tropo_zenith_sigma_m;
    m.troposphere_mapping = 1.0 / sin_el;
    m.troposphere_tau_s = opt_.tropo_tau_s;
    std::string d_code = code;
    d_code[0] = 'D';
    if (const gnss::ObservationValue* d = so.find(d_code); d != nullptr && d->value != 0.0) {
      m.has_doppler = true;
      m.range_rate_mps = factors::SatelliteMeasurement::rangeRateFromDoppler(d->value, geodesy::kSpeedOfLight / freq);
      m.sigma_range_rate_mps = f * std::sqrt(opt_.doppler_sigma_a_mps * opt_.doppler_sigma_a_mps +
                                             opt_.doppler_sigma_b_mps * opt_.doppler_sigma_b_mps / (sin_el * sin_el));
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace imgiv::estimator
