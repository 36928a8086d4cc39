#include "imgiv/gnss/satellite_id.h"

#include <cctype>
#include <cstdio>

namespace imgiv::gnss {

char systemLetter(GnssSystem system) {
  switch (system) {
    case GnssSystem::kGps: return 'G';
    case GnssSystem::kGlonass: return 'R';
    case GnssSystem::kGalileo: return 'E';
    case GnssSystem::kBeidou: return 'C';
    case GnssSystem::kQzss: return 'J';
    case GnssSystem::kIrnss: return 'I';
    case GnssSystem::kSbas: return 'S';
  }
  return '?';
}

std::optional<GnssSystem> systemFromLetter(char letter) {
  switch (letter) {
    case 'G': case ' ': return GnssSystem::kGps;
    case 'R': return GnssSystem::kGlonass;
    case 'E': return GnssSystem::kGalileo;
    case 'C': return GnssSystem::kBeidou;
    case 'J': return GnssSystem::kQzss;
    case 'I': return GnssSystem::kIrnss;
    case 'S': return GnssSystem::kSbas;
    default: return std::nullopt;
  }
}

std::string systemName(GnssSystem system) {
  switch (system) {
    case GnssSystem::kGps: return "GPS";
    case GnssSystem::kGlonass: return "GLONASS";
    case GnssSystem::kGalileo: return "Galileo";
    case GnssSystem::kBeidou: return "BeiDou";
    case GnssSystem::kQzss: return "QZSS";
    case GnssSystem::kIrnss: return "IRNSS";
    case GnssSystem::kSbas: return "SBAS";
  }
  return "unknown";
}

std::string SatelliteId::toString() const {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%c%02d", systemLetter(system), prn);
  return buf;
}

std::optional<SatelliteId> SatelliteId::parse(std::string_view text) {
  // Trim trailing blanks only: the letter column may be blank in RINEX 2 (GPS).
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (text.empty()) return std::nullopt;
  char letter = ' ';
  std::string_view digits = text;
  if (!std::isdigit(static_cast<unsigned char>(text.front())) && text.front() != ' ') {
    letter = text.front();
    digits = text.substr(1);
  }
  while (!digits.empty() && digits.front() == ' ') digits.remove_prefix(1);
  if (digits.empty() || digits.size() > 3) return std::nullopt;
  int prn = 0;
  for (char ch : digits) {
    if (!std::isdigit(static_cast<unsigned char>(ch))) return std::nullopt;
    prn = prn * 10 + (ch - '0');
  }
  auto system = systemFromLetter(letter);
  if (!system || prn <= 0) return std::nullopt;
  // RINEX 3 QZSS and SBAS use PRN-192 and PRN-100; some writers put the full PRN.
  if (*system == GnssSystem::kQzss && prn >= 193) prn -= 192;
  if (*system == GnssSystem::kSbas && prn >= 100) prn -= 100;
  return SatelliteId{*system, prn};
}

}  // namespace imgiv::gnss
