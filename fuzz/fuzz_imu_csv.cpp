// libFuzzer target: the two readers of an EuRoC-order IMU CSV (t_ns,w_xyz,a_xyz), both on the
// csv table (imgiv/csv/csv_table.h): sim::readImuCsv (the dataset's imu.csv) and
// vision::readGyroCsv (the tracker's gyro aid).
#include "fuzz_support.h"
#include "imgiv/sim/dataset_csv.h"
#include "imgiv/vision/gyro_integration.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = imgiv::fuzz::writeScratch(data, size, "-imu.csv");
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::sim::readImuCsv(path); });
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::vision::readGyroCsv(path); });
  return 0;
}
