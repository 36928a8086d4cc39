#include "imgiv/sim/dataset_csv.h"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace imgiv::sim {
namespace {

struct File {
  explicit File(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "wb")) {
    if (!f_) throw std::runtime_error(path + ": cannot open for writing");
    std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
  }
  ~File() {
    if (f_) std::fclose(f_);
  }
  void close() {
    const bool bad = std::ferror(f_) != 0;
    const int rc = std::fclose(f_);
    f_ = nullptr;
    if (bad || rc != 0) throw std::runtime_error(path_ + ": write failed");
  }
  std::FILE* get() { return f_; }
  std::string path_;
  std::FILE* f_;
};

std::int64_t parseInt(const std::string& s, const std::string& path, std::size_t line) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0')
    throw std::runtime_error(path + ":" + std::to_string(line) + ": '" + s + "' is not an integer");
  if (errno == ERANGE)  // strtoll clamps to LLONG_MIN/MAX: a t_ns beyond ±292 years is garbage
    throw std::runtime_error(path + ":" + std::to_string(line) + ": integer '" + s + "' out of range");
  return v;
}
double parseDouble(const std::string& s, const std::string& path, std::size_t line) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0')
    throw std::runtime_error(path + ":" + std::to_string(line) + ": '" + s + "' is not a number");
  return v;
}

}  // namespace

std::vector<std::vector<std::string>> readCsvFields(const std::string& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      std::string field = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      // trim blanks
      const auto a = field.find_first_not_of(" \t"), b = field.find_last_not_of(" \t");
      f.push_back(a == std::string::npos ? "" : field.substr(a, b - a + 1));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (f.size() != columns)
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected " + std::to_string(columns) +
                               " fields, found " + std::to_string(f.size()));
    f.push_back(std::to_string(n));  // line number for the caller's messages
    rows.push_back(std::move(f));
  }
  return rows;
}

void writeImuCsv(const std::string& path, const std::vector<ImuCsvRow>& rows) {
  File f(path);
  std::fputs("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
             "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n", f.get());
  for (const auto& r : rows)
    std::fprintf(f.get(), "%" PRId64 ",%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", r.t_ns, r.gyro.x(), r.gyro.y(), r.gyro.z(),
                 r.accel.x(), r.accel.y(), r.accel.z());
  f.close();
}

std::vector<ImuCsvRow> readImuCsv(const std::string& path) {
  std::vector<ImuCsvRow> out;
  for (const auto& f : readCsvFields(path, 7)) {
    const std::size_t line = std::stoul(f[7]);
    ImuCsvRow r;
    r.t_ns = parseInt(f[0], path, line);
    for (int k = 0; k < 3; ++k) {
      r.gyro[k] = parseDouble(f[1 + k], path, line);
      r.accel[k] = parseDouble(f[4 + k], path, line);
    }
    out.push_back(r);
  }
  return out;
}

void writeGroundTruthCsv(const std::string& path, const std::vector<GroundTruthRow>& rows) {
  File f(path);
  std::fputs("#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w [],q_x [],q_y [],q_z [],v_x [m s^-1],v_y [m s^-1],"
             "v_z [m s^-1],b_w_x [rad s^-1],b_w_y [rad s^-1],b_w_z [rad s^-1],b_a_x [m s^-2],b_a_y [m s^-2],"
             "b_a_z [m s^-2]\n", f.get());
  for (const auto& r : rows) {
    Eigen::Quaterniond q = r.q_wb.normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign convention: q_w >= 0
    std::fprintf(f.get(),
                 "%" PRId64 ",%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n",
                 r.t_ns, r.p_w.x(), r.p_w.y(), r.p_w.z(), q.w(), q.x(), q.y(), q.z(), r.v_w.x(), r.v_w.y(),
                 r.v_w.z(), r.b_g.x(), r.b_g.y(), r.b_g.z(), r.b_a.x(), r.b_a.y(), r.b_a.z());
  }
  f.close();
}

std::vector<GroundTruthRow> readGroundTruthCsv(const std::string& path) {
  std::vector<GroundTruthRow> out;
  for (const auto& f : readCsvFields(path, 17)) {
    const std::size_t line = std::stoul(f[17]);
    double v[17];
    for (int k = 1; k < 17; ++k) v[k] = parseDouble(f[k], path, line);
    GroundTruthRow r;
    r.t_ns = parseInt(f[0], path, line);
    r.p_w = {v[1], v[2], v[3]};
    r.q_wb = Eigen::Quaterniond(v[4], v[5], v[6], v[7]);
    r.v_w = {v[8], v[9], v[10]};
    r.b_g = {v[11], v[12], v[13]};
    r.b_a = {v[14], v[15], v[16]};
    out.push_back(r);
  }
  return out;
}

void writeLandmarksCsv(const std::string& path, const std::vector<LandmarkCsvRow>& rows) {
  File f(path);
  std::fputs("#landmark_id,x [m],y [m],z [m],kind (0 fence 1 stand 2 tree 3 building 4 ground)\n", f.get());
  for (const auto& r : rows)
    std::fprintf(f.get(), "%d,%.6f,%.6f,%.6f,%d\n", r.id, r.p_w.x(), r.p_w.y(), r.p_w.z(), r.kind);
  f.close();
}

std::vector<LandmarkCsvRow> readLandmarksCsv(const std::string& path) {
  std::vector<LandmarkCsvRow> out;
  for (const auto& f : readCsvFields(path, 5)) {
    const std::size_t line = std::stoul(f[5]);
    LandmarkCsvRow r;
    r.id = static_cast<int>(parseInt(f[0], path, line));
    r.p_w = {parseDouble(f[1], path, line), parseDouble(f[2], path, line), parseDouble(f[3], path, line)};
    r.kind = static_cast<int>(parseInt(f[4], path, line));
    out.push_back(r);
  }
  return out;
}

}  // namespace imgiv::sim
