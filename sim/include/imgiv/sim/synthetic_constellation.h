#pragma once
// A synthetic broadcast constellation: GPS, GLONASS, Galileo and BeiDou (GEO, IGSO, MEO) as
// RINEX-ready broadcast ephemerides, so that a simulation needs nothing outside the repository.
//  * GPS: 30 satellites, 6 planes (Walker-like, 60° apart in node), i = 55°, a = 26 559.7 km;
//  * GLONASS: 24 satellites, 3 planes × 8 slots, i = 64.8°, a = 25 508 km, the real slot ->
//    frequency channel table (antipodal slots share a channel), PZ-90 state vectors at toe
//    every 30 min (UTC hh:15, hh:45), each record propagated from the previous one with the
//    gnss module's own GLONASS integrator so that the orbit is continuous over record changes;
//  * Galileo: 24 satellites, Walker 24/3/1, i = 56°, a = 29 600 km;
//  * BeiDou: 5 GEO (C01-C05 at 140, 80, 110.5, 160, 58.75° E; broadcast in the GEO frame of
//    BDS-SIS-ICD-B1I 5.2.4.12), 7 IGSO (i = 55°, ground track crossing the equator at 118° E),
//    24 MEO (Walker 24/3/1, i = 55°, a = 27 906 km).
// Keplerian records: toe every 2 h (GPS), 1 h (Galileo, BeiDou, in their own time), e in
// 0.001-0.015, random argument of perigee, no harmonic corrections, a nodal regression of
// -8e-9 rad/s, random clocks (|af0| < 0.5 ms, af1 ~ 1e-11) and group delays (TGD/BGD of a few
// ns). Every stored number is rounded to what RINEX's D19.12 fields hold, so the simulated
// orbits are exactly those an estimator reads back from nav.rnx.
#include <cstdint>

#include "imgiv/gnss/gnss_time.h"
#include "imgiv/gnss/navigation_data.h"

namespace imgiv::sim {

struct ConstellationSelection {
  bool gps = true, glonass = true, galileo = true, beidou = true;
};

/// Ephemerides valid over [start - 1 h, start + duration + 1 h].
gnss::NavigationData makeSyntheticConstellation(const gnss::GnssTime& start, double duration_s,
                                                std::uint64_t seed, const ConstellationSelection& systems = {});

/// The GLONASS frequency channel of a slot (1..24) in the synthetic constellation.
int syntheticGlonassChannel(int slot);

}  // namespace imgiv::sim
