#pragma once
// RINEX observation data in memory (RINEX 3.04 sections 5.1-5.2; RINEX 2 codes are mapped to
// RINEX 3 codes on reading, e.g. C1 -> C1C, P2 -> C2W, L1 -> L1C).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/gnss/gnss_time.h"
#include "imgiv/gnss/satellite_id.h"

namespace imgiv::gnss {

struct ObservationHeader {
  double version = 3.04;
  char file_system = 'M';            // 'G', 'R', 'E', 'C', 'J' or 'M' (mixed)
  std::string program, run_by, date;
  std::string marker_name, marker_number, marker_type;
  std::string observer, agency;
  std::string receiver_number, receiver_type, receiver_version;
  std::string antenna_number, antenna_type;
  Eigen::Vector3d approx_position_m = Eigen::Vector3d::Zero();  // APPROX POSITION XYZ (ECEF)
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();  // ANTENNA: DELTA H/E/N
  /// SYS / # / OBS TYPES: the RINEX 3 codes of each system in file order.
  std::map<GnssSystem, std::vector<std::string>> obs_types;
  double interval_s = 0;                  // INTERVAL, 0 when absent
  std::optional<GnssTime> time_of_first_obs;
  std::optional<GnssTime> time_of_last_obs;
  std::string time_system = "GPS";        // of TIME OF FIRST OBS
  std::map<int, int> glonass_slots;       // GLONASS SLOT / FRQ #: slot -> frequency channel
  std::optional<int> leap_seconds;        // LEAP SECONDS
  std::string signal_strength_unit;       // e.g. DBHZ
  std::vector<std::string> comments;
};

/// One observable of a satellite at an epoch.
struct ObservationValue {
  double value = 0;  // pseudorange m, phase cycles, Doppler Hz, C/N0 dB-Hz
  int lli = 0;       // loss of lock indicator (0-7), 0 when blank
  int ssi = 0;       // signal strength indicator (1-9), 0 when blank
};

/// All observables of one satellite at an epoch, keyed by RINEX 3 code ("C1C", "L1C", "D1C", "S1C").
struct SatelliteObservation {
  SatelliteId sat;
  std::map<std::string, ObservationValue> values;

  const ObservationValue* find(const std::string& code) const {
    auto it = values.find(code);
    return it == values.end() ? nullptr : &it->second;
  }
};

struct ObservationEpoch {
  GnssTime time;                 // receiver time tag (GPST)
  int flag = 0;                  // epoch flag: 0 ok, 1 power failure, 2-5 events, 6 cycle slips
  double receiver_clock_offset_s = 0;  // as in the file (0 when absent)
  std::vector<SatelliteObservation> satellites;

  const SatelliteObservation* find(const SatelliteId& sat) const {
    for (const auto& s : satellites)
      if (s.sat == sat) return &s;
    return nullptr;
  }
};

struct ObservationData {
  ObservationHeader header;
  std::vector<ObservationEpoch> epochs;
  /// Counted skips while reading: unknown systems, unknown codes, event records.
  int skipped_unknown_system = 0;
  int skipped_unknown_code = 0;
  int skipped_event_records = 0;
};

}  // namespace imgiv::gnss
