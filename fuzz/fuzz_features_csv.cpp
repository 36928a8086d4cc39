// libFuzzer target: vision::readFeaturesCsv (cam0/features.csv: t_ns,feature_id,u,v) and
// vision::readEurocImageList (cam0/data.csv: timestamp,filename) on the same bytes.
#include <filesystem>

#include "fuzz_support.h"
#include "imgiv/vision/features_csv.h"
#include "imgiv/vision/image_list.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = imgiv::fuzz::writeScratch(data, size, "-features.csv");
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::vision::readFeaturesCsv(path); });
  // The image list is read from <cam_dir>/data.csv: a per-process folder holding the input.
  static const std::string cam_dir = path + ".cam0";
  static const bool made = std::filesystem::create_directories(cam_dir) || true;
  (void)made;
  std::filesystem::copy_file(path, cam_dir + "/data.csv", std::filesystem::copy_options::overwrite_existing);
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::vision::readEurocImageList(cam_dir); });
  return 0;
}
