// libFuzzer target: sim::readGroundTruthCsv (groundtruth.csv, EuRoC state_groundtruth_estimate
// order) and sim::readLandmarksCsv (cam0/landmarks.csv) on the same bytes.
#include "fuzz_support.h"
#include "imgiv/sim/dataset_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = imgiv::fuzz::writeScratch(data, size, "-gt.csv");
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::sim::readGroundTruthCsv(path); });
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::sim::readLandmarksCsv(path); });
  return 0;
}
