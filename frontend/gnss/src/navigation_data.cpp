#include "imgiv/gnss/navigation_data.h"

#include <algorithm>
#include <cmath>

namespace imgiv::gnss {

double maxEphemerisAge(GnssSystem system) {
  // RTKLIB 2.4.3 MAXDTOE*: the half-width of the window around toe in which an ephemeris is used.
  switch (system) {
    case GnssSystem::kGalileo: return 14400.0;
    case GnssSystem::kBeidou: return 21600.0;
    case GnssSystem::kGlonass: return 1800.0;
    case GnssSystem::kSbas: return 360.0;
    default: return 7200.0;
  }
}

void NavigationData::add(const KeplerEphemeris& eph) { kepler_[eph.sat].push_back(eph); }
void NavigationData::add(const GlonassEphemeris& eph) { glonass_[eph.sat].push_back(eph); }

void NavigationData::merge(const NavigationData& other) {
  for (const auto& [sat, list] : other.kepler_)
    for (const auto& e : list) add(e);
  for (const auto& [sat, list] : other.glonass_)
    for (const auto& e : list) add(e);
  if (!gps_klobuchar) gps_klobuchar = other.gps_klobuchar;
  if (!beidou_klobuchar) beidou_klobuchar = other.beidou_klobuchar;
  if (!galileo_nequick) galileo_nequick = other.galileo_nequick;
  if (!leap_seconds) leap_seconds = other.leap_seconds;
  finalize();
}

void NavigationData::finalize() {
  for (auto& [sat, list] : kepler_) {
    std::stable_sort(list.begin(), list.end(), [](const KeplerEphemeris& a, const KeplerEphemeris& b) {
      if (a.toe != b.toe) return a.toe < b.toe;
      if (a.iode != b.iode) return a.iode < b.iode;
      return a.data_source < b.data_source;
    });
    list.erase(std::unique(list.begin(), list.end(),
                           [](const KeplerEphemeris& a, const KeplerEphemeris& b) {
                             return a.toe == b.toe && a.iode == b.iode && a.toc == b.toc &&
                                    a.data_source == b.data_source;
                           }),
               list.end());
  }
  for (auto& [sat, list] : glonass_) {
    std::stable_sort(list.begin(), list.end(),
                     [](const GlonassEphemeris& a, const GlonassEphemeris& b) { return a.toe < b.toe; });
    list.erase(std::unique(list.begin(), list.end(),
                           [](const GlonassEphemeris& a, const GlonassEphemeris& b) {
                             return a.toe == b.toe;
                           }),
               list.end());
  }
}

std::size_t NavigationData::size() const {
  std::size_t n = 0;
  for (const auto& [s, l] : kepler_) n += l.size();
  for (const auto& [s, l] : glonass_) n += l.size();
  return n;
}

std::optional<int> NavigationData::glonassFrequencyChannel(int slot) const {
  auto it = glonass_.find(SatelliteId{GnssSystem::kGlonass, slot});
  if (it == glonass_.end() || it->second.empty()) return std::nullopt;
  return it->second.back().frequency_channel;
}

SelectedEphemeris NavigationData::select(const SatelliteId& sat, const GnssTime& t) const {
  SelectedEphemeris out;
  const double tmax = maxEphemerisAge(sat.system);
  if (sat.system == GnssSystem::kGlonass) {
    auto it = glonass_.find(sat);
    if (it == glonass_.end()) return out;
    double best = tmax + 1.0;
    for (const auto& e : it->second) {
      const double dt = std::fabs(e.toe - t);
      if (dt > tmax || dt > best) continue;
      best = dt;
      out.glonass = &e;
    }
    if (out.glonass != nullptr && out.glonass->health != 0) out.glonass = nullptr;
    return out;
  }
  auto it = kepler_.find(sat);
  if (it == kepler_.end()) return out;
  // Galileo: I/NAV (data source bit 9, "af0-af2, Toc, SISA for E5b,E1") when any exists.
  bool want_inav = false;
  if (sat.system == GnssSystem::kGalileo)
    for (const auto& e : it->second)
      if (e.data_source & (1 << 9)) want_inav = true;
  double best = tmax + 1.0;
  for (const auto& e : it->second) {
    if (want_inav && !(e.data_source & (1 << 9))) continue;
    const double dt = std::fabs(e.toe - t);
    if (dt > tmax + 1.0 || dt > best) continue;
    best = dt;
    out.kepler = &e;
  }
  if (out.kepler != nullptr) {
    int health = out.kepler->health;
    if (sat.system == GnssSystem::kQzss) health &= 0xFE;  // LEX/L1C health bit ignored
    if (health != 0) out.kepler = nullptr;
  }
  return out;
}

}  // namespace imgiv::gnss
