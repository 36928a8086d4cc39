#include "imgiv/sim/dataset_csv.h"

#include <cinttypes>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "imgiv/csv/csv_table.h"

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

// The columns of the tables this file reads (docs/dataset-format.md).
const csv::TableFormat kImuFormat{{"t_ns", "w_x", "w_y", "w_z", "a_x", "a_y", "a_z"}};
const csv::TableFormat kGroundTruthFormat{{"t_ns", "p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z", "v_x", "v_y",
                                           "v_z", "b_g_x", "b_g_y", "b_g_z", "b_a_x", "b_a_y", "b_a_z"}};
const csv::TableFormat kLandmarkFormat{{"landmark_id", "x", "y", "z", "kind"}};

Eigen::Vector3d vector3(const csv::Row& r, std::size_t first) {
  return {r.real(first), r.real(first + 1), r.real(first + 2)};
}

// An int field (ids, kinds): an integer within the range of int.
int intField(const csv::Row& r, std::size_t column) {
  const std::int64_t v = r.integer(column);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    r.fail(column, std::to_string(v) + " is out of the range of int");
  return static_cast<int>(v);
}

}  // namespace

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
  return csv::readTable<ImuCsvRow>(path, kImuFormat, [](const csv::Row& r) {
    return ImuCsvRow{r.integer(0), vector3(r, 1), vector3(r, 4)};
  });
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
  return csv::readTable<GroundTruthRow>(path, kGroundTruthFormat, [](const csv::Row& r) {
    const Eigen::Quaterniond q_wb(r.real(4), r.real(5), r.real(6), r.real(7));
    return GroundTruthRow{r.integer(0), vector3(r, 1), q_wb, vector3(r, 8), vector3(r, 11), vector3(r, 14)};
  });
}

void writeLandmarksCsv(const std::string& path, const std::vector<LandmarkCsvRow>& rows) {
  File f(path);
  std::fputs("#landmark_id,x [m],y [m],z [m],kind (0 fence 1 stand 2 tree 3 building 4 ground)\n", f.get());
  for (const auto& r : rows)
    std::fprintf(f.get(), "%d,%.6f,%.6f,%.6f,%d\n", r.id, r.p_w.x(), r.p_w.y(), r.p_w.z(), r.kind);
  f.close();
}

std::vector<LandmarkCsvRow> readLandmarksCsv(const std::string& path) {
  return csv::readTable<LandmarkCsvRow>(path, kLandmarkFormat, [](const csv::Row& r) {
    return LandmarkCsvRow{intField(r, 0), vector3(r, 1), intField(r, 4)};
  });
}

}  // namespace imgiv::sim
