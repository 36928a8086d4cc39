#pragma once
// The sports-field simulation fed to estimator::Estimator as a host feeds it
// (examples/embed_estimator.cpp), built once before anything is timed: the IMU samples, the
// camera frames lifted to the unit plane with the pixel-to-unit-plane Jacobian of each
// feature, and every GNSS epoch's corrected SatelliteMeasurements (GnssMeasurementBuilder at
// an SPP fix, with the simulator's GNSS noise as dataset_runner reads it from config.yaml).
// Seed 1, no fault, camera on; the correlated GNSS errors as states.
#include <cstddef>
#include <utility>
#include <vector>

#include "imgiv/estimator/estimator.h"

namespace imgiv::bench {

/// A GNSS epoch and how much of the IMU and camera streams to feed before it.
struct GnssInput {
  double t = 0.0;
  std::size_t imu_end = 0;    // feed IMU samples [.., imu_end) before the epoch
  std::size_t frame_end = 0;  // and frames [.., frame_end)
  std::vector<factors::SatelliteMeasurement> meas;
};

struct Stream {
  estimator::EstimatorOptions options;
  std::vector<factors::ImuSample> imu;
  std::vector<std::pair<double, std::vector<estimator::FeatureObservation>>> frames;
  std::vector<GnssInput> gnss;
};

/// The stream of `duration_s` seconds of the scenario, with the estimator options that match it.
Stream makeStream(double duration_s);

}  // namespace imgiv::bench
