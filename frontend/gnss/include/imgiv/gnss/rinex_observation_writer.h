#pragma once
// RINEX 3.04 observation file writing (RINEX 3.04 section 5, Tables A1-A3). Values are written
// F14.3 with LLI and SSI digits (blank when 0), header lines with labels in columns 61-80.
// Reading a written file gives back the same header fields and values (to the format's 1e-3).
#include <fstream>
#include <memory>
#include <ostream>
#include <string>

#include "imgiv/gnss/observation.h"

namespace imgiv::gnss {

class RinexObservationWriter {
 public:
  /// Writes to a file (throws std::runtime_error when it cannot be opened).
  explicit RinexObservationWriter(const std::string& path);
  /// Writes to a stream owned by the caller.
  explicit RinexObservationWriter(std::ostream& os);

  /// Writes the header; the obs_types of the header decide which values are written per epoch.
  void writeHeader(const ObservationHeader& header);
  /// Writes one epoch (time rounded to 1e-7 s); values whose codes are not in the header are dropped.
  void writeEpoch(const ObservationEpoch& epoch);
  void flush() { os_->flush(); }

 private:
  std::unique_ptr<std::ofstream> file_;
  std::ostream* os_ = nullptr;
  ObservationHeader header_;
  bool header_written_ = false;
};

/// Writes a whole file.
void writeRinexObservationFile(const std::string& path, const ObservationHeader& header,
                               const std::vector<ObservationEpoch>& epochs);

/// Formats one RINEX header line: content left-justified in 60 columns, label in 61-80.
std::string rinexHeaderLine(const std::string& content, const std::string& label);

}  // namespace imgiv::gnss
