#include "imgiv/gnss/signal.h"

#include <algorithm>

#include "imgiv/core/geodesy.h"

namespace imgiv::gnss {

double carrierFrequency(GnssSystem system, char band, int k) {
  switch (system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
    case GnssSystem::kSbas:
      if (band == '1') return 1575.42e6;
      if (band == '2') return 1227.60e6;
      if (band == '5') return 1176.45e6;
      if (band == '6') return 1278.75e6;
      return 0.0;
    case GnssSystem::kGalileo:
      if (band == '1') return 1575.42e6;
      if (band == '5') return 1176.45e6;
      if (band == '7') return 1207.140e6;
      if (band == '8') return 1191.795e6;
      if (band == '6') return 1278.75e6;
      return 0.0;
    case GnssSystem::kGlonass:
      if (band == '1') return 1602.0e6 + k * 0.5625e6;
      if (band == '2') return 1246.0e6 + k * 0.4375e6;
      if (band == '3') return 1202.025e6;
      if (band == '4') return 1600.995e6;
      if (band == '6') return 1248.06e6;
      return 0.0;
    case GnssSystem::kBeidou:
      if (band == '2') return 1561.098e6;
      if (band == '1') return 1575.42e6;
      if (band == '7') return 1207.140e6;
      if (band == '6') return 1268.52e6;
      if (band == '5') return 1176.45e6;
      if (band == '8') return 1191.795e6;
      return 0.0;
    case GnssSystem::kIrnss:
      if (band == '5') return 1176.45e6;
      if (band == '9') return 2492.028e6;
      return 0.0;
  }
  return 0.0;
}

std::string primaryPseudorangeCode(GnssSystem system, const std::vector<std::string>& available) {
  std::vector<std::string> priority;
  switch (system) {
    case GnssSystem::kGps: priority = {"C1C", "C1P", "C1Y", "C1W", "C1M", "C1N", "C1S", "C1L", "C1X"}; break;
    case GnssSystem::kGlonass: priority = {"C1P", "C1C"}; break;
    case GnssSystem::kGalileo: priority = {"C1C", "C1A", "C1B", "C1X", "C1Z"}; break;
    case GnssSystem::kQzss: priority = {"C1C", "C1S", "C1L", "C1X", "C1Z"}; break;
    case GnssSystem::kBeidou: priority = {"C2I", "C2Q", "C2X"}; break;
    default: return {};
  }
  for (const auto& c : priority)
    if (std::find(available.begin(), available.end(), c) != available.end()) return c;
  return {};
}

double groupDelayMeters(const KeplerEphemeris& eph, const std::string& code) {
  if (code.size() < 2) return 0.0;
  const char band = code[1];
  switch (eph.sat.system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss: {
      const double f = carrierFrequency(eph.sat.system, band);
      if (f <= 0.0) return 0.0;
      const double g = 1575.42e6 / f;
      return geodesy::kSpeedOfLight * eph.tgd[0] * g * g;
    }
    case GnssSystem::kGalileo: {
      // Galileo OS SIS ICD 5.1.5: single-frequency E1 users apply BGD of the clock's pair.
      const bool fnav = eph.source == EphemerisSource::kGalileoFnav;
      const double bgd = fnav ? eph.tgd[0] : eph.tgd[1];
      const double f = carrierFrequency(eph.sat.system, band);
      if (f <= 0.0) return 0.0;
      if (band == '1') return geodesy::kSpeedOfLight * bgd;
      const double g = 1575.42e6 / f;
      return geodesy::kSpeedOfLight * bgd * g * g;
    }
    case GnssSystem::kBeidou:
      // BDS-SIS-ICD-B1I 5.2.4.10: clocks refer to B3I; B1I uses TGD1, B2I TGD2.
      if (band == '2') return geodesy::kSpeedOfLight * eph.tgd[0];
      if (band == '7') return geodesy::kSpeedOfLight * eph.tgd[1];
      return 0.0;
    default: return 0.0;
  }
}

}  // namespace imgiv::gnss
