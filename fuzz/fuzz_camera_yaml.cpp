// libFuzzer target: vision::loadCameraModel (imgiv config.yaml cam0, Kalibr/EuRoC sensor.yaml,
// camodocal/VINS camera YAML), then a projection round trip through the loaded model.
#include "fuzz_support.h"
#include "imgiv/vision/camera_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = imgiv::fuzz::writeScratch(data, size, "-camera.yaml");
  imgiv::fuzz::expectCleanOutcome([&] {
    const auto cam = imgiv::vision::loadCameraModel(path);
    // A model that loaded must be usable: the image centre's bearing projects somewhere.
    const Eigen::Vector2d centre(0.5 * cam->width(), 0.5 * cam->height());
    const Eigen::Vector3d bearing = cam->unprojectToBearing(centre);
    Eigen::Vector2d uv;
    (void)cam->project(bearing, &uv, nullptr);
  });
  return 0;
}
