#pragma once
// RINEX navigation file reading, versions 2.10-3.05 and 4.00: GPS ('N') and GLONASS ('G') files
// of RINEX 2, per-system and mixed files of RINEX 3 (GPS, GLONASS, Galileo, BeiDou, QZSS;
// IRNSS and SBAS records are skipped and counted). Header: ION ALPHA/BETA, IONOSPHERIC CORR
// (GPSA/GPSB/BDSA/BDSB/GAL), LEAP SECONDS. RINEX 4.00: the '> EPH' records of GPS/QZSS LNAV,
// Galileo INAV/FNAV, BeiDou D1/D2 and GLONASS FDMA (the 3.05 records under a '>' line), and the
// '> ION' records of GPS LNAV, Galileo IFNV and BeiDou D1D2; the other messages (CNAV, CNV1-3,
// SBAS, IRNSS) and the STO and EOP records are skipped and counted in skipped_unknown_system.
// Malformed input throws RinexError.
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
