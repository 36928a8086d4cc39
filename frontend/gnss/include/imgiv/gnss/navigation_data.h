#pragma once
// All broadcast navigation data of a recording: ephemerides of every constellation and the
// header data that matter (ionosphere coefficients, leap seconds). Several files merge into one.
#include <array>
#include <map>
#include <optional>
#include <vector>

#include "imgiv/gnss/ephemeris.h"

namespace imgiv::gnss {

/// Klobuchar coefficients alpha_0..3 (s, s/sc, s/sc^2, s/sc^3) and beta_0..3 (s ... s/sc^3)
/// (IS-GPS-200 20.3.3.5.2.5; BDS-SIS-ICD-B1I 5.2.4.7 uses the same form).
struct KlobucharCoefficients {
  std::array<double, 4> alpha{};
  std::array<double, 4> beta{};
};

/// The ephemeris chosen for a satellite at a time: one of the two pointers is set, or none.
struct SelectedEphemeris {
  const KeplerEphemeris* kepler = nullptr;
  const GlonassEphemeris* glonass = nullptr;
  explicit operator bool() const { return kepler != nullptr || glonass != nullptr; }
};

/// Validity windows |t - toe| used by select(), as RTKLIB's MAXDTOE*: GPS/QZSS 2 h (or half the
/// fit interval), Galileo 4 h... see navigation_data.cpp.
double maxEphemerisAge(GnssSystem system);

class NavigationData {
 public:
  void add(const KeplerEphemeris& eph);
  void add(const GlonassEphemeris& eph);
  /// Adds all ephemerides and fills header values that this one lacks.
  void merge(const NavigationData& other);
  /// Sorts and removes duplicates (same satellite, same toe, same IODE); called by readers.
  void finalize();

  /// Nearest toe within validity among healthy ephemerides (RTKLIB seleph/selgeph behaviour).
  /// For Galileo, I/NAV is preferred over F/NAV when both exist.
  SelectedEphemeris select(const SatelliteId& sat, const GnssTime& t) const;

  const std::map<SatelliteId, std::vector<KeplerEphemeris>>& kepler() const { return kepler_; }
  const std::map<SatelliteId, std::vector<GlonassEphemeris>>& glonass() const { return glonass_; }
  std::size_t size() const;

  /// GLONASS frequency channel of a slot from the ephemerides (nullopt when none).
  std::optional<int> glonassFrequencyChannel(int slot) const;

  std::optional<KlobucharCoefficients> gps_klobuchar;
  std::optional<KlobucharCoefficients> beidou_klobuchar;
  std::optional<std::array<double, 3>> galileo_nequick;  // ai0, ai1, ai2
  std::optional<int> leap_seconds;                       // GPS-UTC from the header

 private:
  std::map<SatelliteId, std::vector<KeplerEphemeris>> kepler_;
  std::map<SatelliteId, std::vector<GlonassEphemeris>> glonass_;
};

}  // namespace imgiv::gnss
