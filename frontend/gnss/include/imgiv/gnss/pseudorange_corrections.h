#pragma once
// The correction chain of a code pseudorange, RTKLIB pntpos's (the model of spp.h): the
// satellite at the transmission time t_tx = t_rx − P/c − dt_s (IS-GPS-200 20.3.3.3.3.1, dt_s
// with the relativistic term), the group delay of the code, and, at a receiver position, the
// Klobuchar and Saastamoinen delays. SPP (spp.h) and the estimator's measurement builder take
// their terms from here; the line of sight (elevation, range with Sagnac) is line_of_sight.h.
#include <optional>
#include <string>

#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/gnss_time.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/navigation_data.h"
#include "imgiv/gnss/observation.h"
#include "imgiv/gnss/satellite_state.h"

namespace imgiv::gnss {

struct SatelliteAtTransmission {
  SatelliteState state;       // position, velocity, clock (bias, drift), URA, health at t_tx
  double frequency_hz = 0;    // carrier of the code (GLONASS: the satellite's FDMA channel)
  double group_delay_m = 0;   // TGD / BGD of the code (groupDelayMeters); 0 for GLONASS
};

/// The satellite of a pseudorange_m on `code` received at t_rx. The GLONASS channel comes from
/// the header's SLOT / FRQ list, else from the ephemeris. nullopt without an ephemeris valid at
/// t_rx or without a carrier for the code.
std::optional<SatelliteAtTransmission> satelliteAtTransmission(const NavigationData& nav,
                                                               const ObservationHeader& header,
                                                               const SatelliteId& sat,
                                                               const std::string& code,
                                                               const GnssTime& t_rx, double pseudorange_m);

struct AtmosphericDelays {
  double ionosphere_m = 0;   // Klobuchar slant delay at the signal's frequency
  double troposphere_m = 0;  // Saastamoinen slant delay
};

/// The delays at receiver rx (geodetic) for a satellite seen at azel, on frequency_hz.
/// klobuchar null: no ionosphere; troposphere false: no troposphere (0 in either field).
AtmosphericDelays atmosphericDelays(const KlobucharCoefficients* klobuchar, bool troposphere,
                                    const GnssTime& t, const geodesy::Geodetic& rx,
                                    const ElevationAzimuth& azel, double frequency_hz);

}  // namespace imgiv::gnss
