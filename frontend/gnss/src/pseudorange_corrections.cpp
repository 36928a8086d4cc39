#include "imgiv/gnss/pseudorange_corrections.h"

#include "imgiv/gnss/ionosphere.h"
#include "imgiv/gnss/signal.h"
#include "imgiv/gnss/troposphere.h"

namespace imgiv::gnss {

std::optional<SatelliteAtTransmission> satelliteAtTransmission(const NavigationData& nav,
                                                               const ObservationHeader& header,
                                                               const SatelliteId& sat,
                                                               const std::string& code,
                                                               const GnssTime& t_rx, double pseudorange_m) {
  const SelectedEphemeris eph = nav.select(sat, t_rx);
  if (!eph) return std::nullopt;
  int channel = 0;
  if (eph.glonass != nullptr) {
    channel = eph.glonass->frequency_channel;
    auto slot = header.glonass_slots.find(sat.prn);
    if (slot != header.glonass_slots.end()) channel = slot->second;
  }
  SatelliteAtTransmission out;
  out.frequency_hz = carrierFrequency(sat.system, code[1], channel);
  if (out.frequency_hz <= 0.0) return std::nullopt;
  GnssTime t_tx = t_rx - pseudorange_m / geodesy::kSpeedOfLight;
  if (eph.kepler != nullptr) {
    t_tx -= satelliteClockBias(*eph.kepler, t_tx);
    out.state = computeSatelliteState(*eph.kepler, t_tx);
    out.group_delay_m = groupDelayMeters(*eph.kepler, code);
  } else {
    t_tx -= satelliteClockBias(*eph.glonass, t_tx);
    out.state = computeSatelliteState(*eph.glonass, t_tx);
  }
  return out;
}

AtmosphericDelays atmosphericDelays(const KlobucharCoefficients* klobuchar, bool troposphere,
                                    const GnssTime& t, const geodesy::Geodetic& rx,
                                    const ElevationAzimuth& azel, double frequency_hz) {
  AtmosphericDelays out;
  if (klobuchar != nullptr) out.ionosphere_m = klobucharDelay(*klobuchar, t, rx, azel, frequency_hz);
  if (troposphere) out.troposphere_m = saastamoinenDelay(rx, azel.elevation);
  return out;
}

}  // namespace imgiv::gnss
