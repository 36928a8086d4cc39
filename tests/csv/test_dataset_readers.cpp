// The dataset's readers built on csv::forEachRow (sim/dataset_csv.h, vision's features, image
// list and gyro readers): a time in seconds where integer nanoseconds are expected is rejected
// by each with the file, line and column; a valid imu.csv reads back the literal numbers.
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "imgiv/sim/dataset_csv.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/gyro_integration.h"
#include "imgiv/vision/image_list.h"

namespace imgiv {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("imgiv_csv_readers_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string messageOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "did not throw";
  return {};
}

TEST(DatasetReaders, ImuCsvReadsTheNumbersWritten) {
  const fs::path p = scratch() / "imu.csv";
  std::ofstream(p) << "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n"
                      "1403636579758555648,-0.0020943951023931952,0.017453292519943295,0.0775,"
                      "9.0874956666666655,0.13075533333333333,-3.6938381666666662\n";
  const std::vector<sim::ImuCsvRow> rows = sim::readImuCsv(p.string());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].t_ns, 1403636579758555648LL);
  EXPECT_EQ(rows[0].gyro.x(), -0.0020943951023931952);
  EXPECT_EQ(rows[0].gyro.y(), 0.017453292519943295);
  EXPECT_EQ(rows[0].gyro.z(), 0.0775);
  EXPECT_EQ(rows[0].accel.x(), 9.0874956666666655);
  EXPECT_EQ(rows[0].accel.y(), 0.13075533333333333);
  EXPECT_EQ(rows[0].accel.z(), -3.6938381666666662);
  const std::vector<vision::GyroSample> gyro = vision::readGyroCsv(p.string());
  ASSERT_EQ(gyro.size(), 1u);
  EXPECT_EQ(gyro[0].t_ns, rows[0].t_ns);
  EXPECT_EQ(gyro[0].w, rows[0].gyro);
  fs::remove_all(p.parent_path());
}

TEST(DatasetReaders, EveryReaderRejectsATimeInSeconds) {
  const fs::path d = scratch();
  const std::string seconds = "1403636579.758";
  std::ofstream(d / "imu.csv") << "#t_ns,w_x,w_y,w_z,a_x,a_y,a_z\n" << seconds << ",0,0,0,0,0,9.8\n";
  std::ofstream(d / "groundtruth.csv") << "#t_ns,...\n" << seconds << ",0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n";
  std::ofstream(d / "features.csv") << "t_ns,feature_id,u,v\n" << seconds << ",3,10.5,20.5\n";
  fs::create_directories(d / "cam0");
  std::ofstream(d / "cam0" / "data.csv") << "#timestamp [ns],filename\n" << seconds << ",1403636579758000000.png\n";
  const std::string in_seconds = ":2:1: ";
  auto expectSeconds = [&](const fs::path& file, const std::string& column, const std::string& message) {
    EXPECT_NE(message.find(file.string() + in_seconds + column + ": '" + seconds + "' has a decimal point"),
              std::string::npos)
        << message;
  };
  expectSeconds(d / "imu.csv", "t_ns", messageOf([&] { sim::readImuCsv((d / "imu.csv").string()); }));
  expectSeconds(d / "imu.csv", "t_ns", messageOf([&] { vision::readGyroCsv((d / "imu.csv").string()); }));
  expectSeconds(d / "groundtruth.csv", "t_ns",
                messageOf([&] { sim::readGroundTruthCsv((d / "groundtruth.csv").string()); }));
  expectSeconds(d / "features.csv", "t_ns", messageOf([&] { vision::readFeaturesCsv((d / "features.csv").string()); }));
  expectSeconds(d / "cam0" / "data.csv", "timestamp",
                messageOf([&] { vision::readEurocImageList((d / "cam0").string()); }));
  fs::remove_all(d);
}

TEST(DatasetReaders, GyroTimesMustIncrease) {
  const fs::path p = scratch() / "imu.csv";
  std::ofstream(p) << "10,0,0,0,0,0,9.8\n10,0,0,0,0,0,9.8\n";
  const std::string m = messageOf([&] { vision::readGyroCsv(p.string()); });
  EXPECT_NE(m.find(p.string() + ":2:1: t_ns: time stamps must increase"), std::string::npos) << m;
  fs::remove_all(p.parent_path());
}

}  // namespace
}  // namespace imgiv
