#pragma once
// Rig: the sensor suite a simulation uses — camera model and extrinsic, IMU noise in the data,
// the IMU noise written to config.yaml for the estimator, rates.
//  * "euroc": the EuRoC VI-sensor: cam0 pinhole + radial-tangential with its Kalibr calibration
//    and T_BS (EuRoC MAV dataset, cam0/sensor.yaml); ADIS16448 noise (imu0/sensor.yaml) both in
//    the data and in config.yaml.
//  * "gvins": the paper's own rig (GVINS-Dataset data/visensor_parameters): the left camera's MEI
//    model with its extrinsic; ADIS16448 noise in the data, GVINS' inflated VINS-style values
//    (acc_n 0.08, gyr_n 0.004, acc_w 4e-5, gyr_w 2e-6) in config.yaml, as GVINS ran it.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "imgiv/sim/imu_simulator.h"
#include "imgiv/vision/camera_model.h"

namespace imgiv::sim {

struct Rig {
  std::string name;
  std::unique_ptr<vision::CameraModel> camera;  // with extrinsic, rate and sigma_px set
  ImuNoiseModel imu_noise_true;                 // what the data are generated with
  ImuNoiseModel imu_noise_config;               // what config.yaml tells the estimator
  double imu_rate_hz = 200.0;
  double camera_rate_hz = 20.0;
};

/// "euroc" or "gvins"; throws std::invalid_argument otherwise.
Rig makeRig(const std::string& name);

}  // namespace imgiv::sim
