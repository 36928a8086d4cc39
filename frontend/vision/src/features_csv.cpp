#include "imgiv/vision/features_csv.h"

#include <cinttypes>
#include <cstdio>
#include <stdexcept>

#include "csv_parsing.h"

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
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open features file");
  std::vector<FeatureObservation> rows;
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view s = detail::trim(line);
    if (s.empty() || s.front() == '#') continue;
    if (line_no == 1 && s.substr(0, 4) == "t_ns") continue;
    const auto f = detail::splitCommas(s);
    if (f.size() != 4)
      detail::csvFail(path, line_no, "expected 4 fields t_ns,feature_id,u,v, got " + std::to_string(f.size()));
    FeatureObservation o;
    o.t_ns = detail::parseInt<std::int64_t>(f[0], path, line_no, "t_ns");
    o.feature_id = detail::parseInt<std::uint64_t>(f[1], path, line_no, "feature_id");
    o.u = detail::parseDouble(f[2], path, line_no, "u");
    o.v = detail::parseDouble(f[3], path, line_no, "v");
    rows.push_back(o);
  }
  return rows;
}

}  // namespace imgiv::vision
