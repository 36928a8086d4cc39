#pragma once
// RINEX navigation file reading, versions 2.10-3.05: GPS ('N') and GLONASS ('G') files of
// RINEX 2, per-system and mixed files of RINEX 3 (GPS, GLONASS, Galileo, BeiDou, QZSS;
// IRNSS and SBAS records are skipped and counted). Header: ION ALPHA/BETA, IONOSPHERIC CORR
// (GPSA/GPSB/BDSA/BDSB/GAL), LEAP SECONDS. Malformed input throws RinexError.
#include <istream>
#include <string>
#include <vector>

#include "imgiv/gnss/navigation_data.h"
#include "imgiv/gnss/rinex_error.h"

namespace imgiv::gnss {

struct NavigationReadStats {
  int records = 0;
  int skipped_unknown_system = 0;
};

NavigationData readRinexNavigation(const std::string& path, NavigationReadStats* stats = nullptr);
NavigationData readRinexNavigation(std::istream& is, const std::string& name,
                                   NavigationReadStats* stats = nullptr);
/// Reads several files (e.g. one a constellation) and merges them.
NavigationData readRinexNavigationFiles(const std::vector<std::string>& paths,
                                        NavigationReadStats* stats = nullptr);

}  // namespace imgiv::gnss
