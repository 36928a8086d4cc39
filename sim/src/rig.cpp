#include "imgiv/sim/rig.h"

#include <stdexcept>

#include "imgiv/vision/mei_camera.h"
#include "imgiv/vision/pinhole_radtan_camera.h"

namespace imgiv::sim {

Rig makeRig(const std::string& name) {
  Rig rig;
  rig.name = name;
  const ImuNoiseModel adis;  // ADIS16448 (EuRoC imu0/sensor.yaml), the defaults
  rig.imu_noise_true = adis;
  rig.imu_noise_config = adis;
  if (name == "euroc") {
    // EuRoC MAV cam0/sensor.yaml (Kalibr): intrinsics fu fv cu cv, radial-tangential, T_BS.
    auto cam = std::make_unique<vision::PinholeRadTanCamera>(752, 480, 458.654, 457.296, 367.215, 248.375,
                                                             -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05);
    Eigen::Matrix4d T;
    T << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,  //
        0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,         //
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,     //
        0.0, 0.0, 0.0, 1.0;
    cam->setExtrinsic(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>());
    rig.camera = std::move(cam);
  } else if (name == "gvins") {
    // GVINS-Dataset visensor_parameters/left_camera.yaml (MEI; extrinsicRotation = R^imu_cam).
    auto cam = std::make_unique<vision::MeiCamera>(752, 480, 1.8476540167437447, 1338.1845333957547,
                                                   1340.1190112672946, 378.7909740462579, 217.69105287172025,
                                                   -0.06597811223735722, 0.8559479340704287,
                                                   -0.0006445829733139821, 0.0015137487236065916);
    Eigen::Matrix3d R;
    R << 0.9999890386957373, -0.0043227774403168, 0.0017989117755288,  //
        0.0043276579084841, 0.9999869417854389, -0.0027180205355500,    //
        -0.0017871388870994, 0.0027257758172719, 0.9999946881262878;
    const Eigen::Vector3d t(-0.0759472920952561, -0.0039320527565750, -0.0016395029500217);
    cam->setExtrinsic(R, t);
    rig.camera = std::move(cam);
    // GVINS-Dataset visensor_parameters/imu.yaml (VINS convention, continuous-time densities).
    rig.imu_noise_config.accelerometer_noise_density = 0.08;
    rig.imu_noise_config.gyroscope_noise_density = 0.004;
    rig.imu_noise_config.accelerometer_random_walk = 0.00004;
    rig.imu_noise_config.gyroscope_random_walk = 2.0e-6;
  } else {
    throw std::invalid_argument("unknown rig '" + name + "' (euroc or gvins)");
  }
  rig.camera->setRateHz(rig.camera_rate_hz);
  rig.camera->setSigmaPx(1.0);
  return rig;
}

}  // namespace imgiv::sim
