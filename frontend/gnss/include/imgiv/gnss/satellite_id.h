#pragma once
// Satellite identifiers as in RINEX 3.04 section 3.5: a constellation letter and a PRN/slot number.
#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace imgiv::gnss {

enum class GnssSystem : std::uint8_t {
  kGps = 0,      // G
  kGlonass = 1,  // R
  kGalileo = 2,  // E
  kBeidou = 3,   // C
  kQzss = 4,     // J
  kIrnss = 5,    // I
  kSbas = 6,     // S
};
inline constexpr int kNumGnssSystems = 7;

/// The RINEX letter: G R E C J I S.
char systemLetter(GnssSystem system);
/// The system of a RINEX letter; nullopt for an unknown letter. ' ' is GPS (RINEX 2).
std::optional<GnssSystem> systemFromLetter(char letter);
/// "GPS", "GLONASS", "Galileo", "BeiDou", "QZSS", "IRNSS", "SBAS".
std::string systemName(GnssSystem system);

struct SatelliteId {
  GnssSystem system = GnssSystem::kGps;
  int prn = 0;  // PRN (GPS, Galileo, BeiDou), slot (GLONASS), PRN-192 (QZSS), PRN-100 (SBAS)

  /// "G05", "R24", "J01".
  std::string toString() const;
  /// Parses "G05", "G 5", " 5" (RINEX 2 GPS), "R24"...; nullopt when malformed or unknown.
  static std::optional<SatelliteId> parse(std::string_view text);

  /// A unique integer: 1000 * system + prn (e.g. G05 -> 5, R24 -> 1024, C30 -> 3030).
  std::int64_t toIndex() const { return static_cast<std::int64_t>(system) * 1000 + prn; }
  static SatelliteId fromIndex(std::int64_t index) {
    return {static_cast<GnssSystem>(index / 1000), static_cast<int>(index % 1000)};
  }

  auto operator<=>(const SatelliteId& other) const = default;
  bool operator==(const SatelliteId& other) const = default;
};

}  // namespace imgiv::gnss

template <>
struct std::hash<imgiv::gnss::SatelliteId> {
  std::size_t operator()(const imgiv::gnss::SatelliteId& sat) const noexcept {
    return std::hash<std::int64_t>{}(sat.toIndex());
  }
};
