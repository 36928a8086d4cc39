#include "imgiv/vision/features_csv.h"

#include <cinttypes>
#include <cstdio>
#include <stdexcept>

#include "imgiv/csv/csv_table.h"

namespace imgiv::vision {

FeaturesCsvWriter::FeaturesCsvWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  out_ << "t_ns,feature_id,u,v\n";
}

void FeaturesCsvWriter::write(const FeatureObservation& obs) {
  char buf[128];
  const int n = std::snprintf(buf, sizeof(buf), "%" PRId64 ",%" PRIu64 ",%.6f,%.6f\n", obs.t_ns,
                              obs.feature_id, obs.u, obs.v);
  out_.write(buf, n);
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

void FeaturesCsvWriter::write(const std::vector<FeatureObservation>& rows) {
  for (const FeatureObservation& r : rows) write(r);
}

void FeaturesCsvWriter::close() {
  out_.close();
  if (out_.fail()) throw std::runtime_error(path_ + ": write failed on close");
}

void writeFeaturesCsv(const std::string& path, const std::vector<FeatureObservation>& rows) {
  FeaturesCsvWriter w(path);
  w.write(rows);
  w.close();
}

std::vector<FeatureObservation> readFeaturesCsv(const std::string& path) {
  static const csv::TableFormat format{{"t_ns", "feature_id", "u", "v"}};
  return csv::readTable<FeatureObservation>(path, format, [](const csv::Row& r) {
    return FeatureObservation{r.integer(0), r.unsignedInteger(1), r.real(2), r.real(3)};
  });
}

}  // namespace imgiv::vision
