#pragma once
// Signals: carrier frequency of a RINEX 3 code for a satellite, the pseudorange code a receiver
// file offers per system (RTKLIB's code priorities), and the group delay of a code.
#include <optional>
#include <string>
#include <vector>

#include "imgiv/gnss/ephemeris.h"
#include "imgiv/gnss/satellite_id.h"

namespace imgiv::gnss {

/// Carrier frequency (Hz) of the band of a code (second character) for a system; GLONASS FDMA
/// bands 1 and 2 need the frequency channel k. 0 when unknown.
double carrierFrequency(GnssSystem system, char band, int glonass_channel = 0);

/// The first-frequency pseudorange code used by single-frequency SPP among the codes of a file
/// (RINEX 3.04 obs types): GPS C1C>C1P>C1W..., GLONASS C1P>C1C, Galileo C1C>C1A>C1B>C1X>C1Z,
/// QZSS C1C>C1S>C1L>C1X>C1Z, BeiDou C2I>C2Q>C2X (B1I). Empty when none.
std::string primaryPseudorangeCode(GnssSystem system, const std::vector<std::string>& available);

/// The broadcast group delay (m) to subtract from a pseudorange of this code (IS-GPS-200
/// 20.3.3.3.3.2: TGD scaled by (f_L1/f)^2; Galileo E1: BGD(E1,E5b) for I/NAV, BGD(E1,E5a) for
/// F/NAV; BeiDou B1I: TGD1, B2I: TGD2). GLONASS: 0 (no delay is broadcast in RINEX).
double groupDelayMeters(const KeplerEphemeris& eph, const std::string& code);

}  // namespace imgiv::gnss
