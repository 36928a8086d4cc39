#pragma once
// RINEX observation file reading, versions 2.10-3.05 (RINEX 2.11 section 5, RINEX 3.04 section 5).
// RINEX 2 two-character codes are mapped to RINEX 3 codes (C1 -> C1C, P1 -> C1W, P2 -> C2W,
// L1 -> L1C, L2 -> L2W, D1 -> D1C, S1 -> S1C, ... for GPS; C1 -> C1C, P1 -> C1P ... for
// GLONASS; Galileo E1/E5a/E5b -> C1X/C5X/C7X). BeiDou band 1 codes of RINEX <= 3.02 (B1I,
// then written "C1I") become "C2I" as RINEX 3.03+ writes them.
// Malformed input throws RinexError (file:line: what was expected); unknown systems and event
// records (epoch flags 2-5) are skipped and counted in ObservationData.
#include <istream>
#include <string>

#include "imgiv/gnss/observation.h"
#include "imgiv/gnss/rinex_error.h"

namespace imgiv::gnss {

ObservationData readRinexObservation(const std::string& path);
/// name is used in error messages.
ObservationData readRinexObservation(std::istream& is, const std::string& name);

}  // namespace imgiv::gnss
