#pragma once
// RINEX 3.04 mixed navigation file writing (RINEX 3.04 section 6, Tables A5-A16): GPS, QZSS,
// Galileo and BeiDou Keplerian records and GLONASS state records, D19.12 written as E19.12.
#include <ostream>
#include <string>

#include "imgiv/gnss/navigation_data.h"

namespace imgiv::gnss {

/// Writes the header (IONOSPHERIC CORR GPSA/GPSB/BDSA/BDSB/GAL, LEAP SECONDS) and every ephemeris.
void writeRinexNavigation(std::ostream& os, const NavigationData& nav,
                          const std::string& program = "imgiv");
void writeRinexNavigationFile(const std::string& path, const NavigationData& nav,
                              const std::string& program = "imgiv");

}  // namespace imgiv::gnss
