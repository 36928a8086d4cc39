#include "estimator_stream.h"

#include <optional>

#include "imgiv/core/geodesy.h"
#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/gnss/spp.h"
#include "imgiv/sim/simulator.h"

namespace imgiv::bench {

namespace {
constexpr double kC = 299792458.0;
}  // namespace

Stream makeStream(double duration_s) {
  sim::SimulationOptions so;
  so.scenario = "sports-field";
  so.faults = "none";
  so.seed = 1;
  so.duration_s = duration_s;
  const sim::SimulationResult data = sim::runSimulation(so);

  Stream s;
  estimator::EstimatorOptions& eo = s.options;
  const sim::ImuNoiseModel& imu = data.rig.imu_noise_config;
  eo.imu.accel_noise_density = imu.accelerometer_noise_density;
  eo.imu.accel_random_walk = imu.accelerometer_random_walk;
  eo.imu.gyro_noise_density = imu.gyroscope_noise_density;
  eo.imu.gyro_random_walk = imu.gyroscope_random_walk;
  eo.gravity_magnitude = data.gravity_mps2;
  eo.enu_origin_ecef = geodesy::geodeticToEcef(data.origin);
  const vision::CameraModel& camera = *data.rig.camera;
  eo.camera.enabled = true;
  eo.camera.T_imu_cam = Pose3(Rot3(Eigen::Matrix3d(camera.R_imu_cam())), camera.t_imu_cam());
  eo.camera.fx = camera.parameters().at(0);
  eo.camera.fy = camera.parameters().at(1);
  if (camera.sigmaPx() > 0.0) eo.camera.sigma_px = camera.sigmaPx();
  // The simulator's GNSS noise, as dataset_runner reads it from the dataset's config.yaml.
  const sim::GnssNoiseModel gn = so.gnss_noise.value_or(sim::GnssNoiseModel{});
  estimator::GnssNoiseOptions go;
  go.elevation_mask_deg = gn.elevation_mask_deg;
  go.code_sigma_a_m = gn.code_sigma_a_m;
  go.code_sigma_b_m = gn.code_sigma_b_m;
  go.multipath_sigma_m = gn.multipath_sigma_m;
  go.tropo_zenith_sigma_m = gn.tropo_zenith_residual_m;
  go.iono_relative_sigma = gn.iono_relative_residual;
  go.doppler_sigma_a_mps = gn.doppler_sigma_a_mps;
  go.doppler_sigma_b_mps = gn.doppler_sigma_b_mps;
  eo.clock_q_bias_m2_per_s = gn.clock_q_bias * kC * kC;
  eo.clock_q_drift_m2_per_s3 = gn.clock_q_drift * kC * kC;
  go.correlated_inflation = go.atmosphere_inflation = 0.0;  // the correlated errors are states
  const estimator::GnssMeasurementBuilder builder(data.nav, data.gnss.header, go);
  gnss::SppSolver spp(data.nav, data.gnss.header);

  for (const sim::ImuSample& m : data.imu.samples) s.imu.push_back(factors::ImuSample{m.t_ns * 1e-9, m.accel, m.gyro});
  for (std::size_t i = 0; i < data.features.size();) {
    const std::int64_t t_ns = data.features[i].t_ns;
    std::vector<estimator::FeatureObservation> frame;
    for (; i < data.features.size() && data.features[i].t_ns == t_ns; ++i) {
      // As the runner lifts features.csv (app/src/dataset_inputs.cpp): the projection's Jacobian
      // at the lifted point maps the pixel noise to the unit plane (without it the vision rows
      // get the σ of an undistorted camera, and the integrity monitor false alarms).
      Eigen::Vector2d xy, uv;
      Eigen::Matrix<double, 2, 3> H;
      if (!camera.liftToUnitPlane(data.features[i].uv, &xy)) continue;
      if (!camera.project(xy.homogeneous(), &uv, &H)) continue;
      frame.push_back({data.features[i].feature_id, xy, H.leftCols<2>()});
    }
    s.frames.emplace_back(t_ns * 1e-9, std::move(frame));
  }
  std::size_t imu_i = 0, frame_i = 0;
  std::optional<Eigen::Vector3d> last_rx;
  for (const sim::GnssEpochSim& g : data.gnss.epochs) {
    GnssInput in;
    in.t = g.epoch.time.gpsSeconds();
    // IMU up to the first sample at or after the epoch; frames up to the epoch (as the runner).
    while (imu_i < s.imu.size() && (imu_i == 0 || s.imu[imu_i - 1].t_s < in.t)) ++imu_i;
    while (frame_i < s.frames.size() && s.frames[frame_i].first <= in.t + 0.01) ++frame_i;
    in.imu_end = imu_i;
    in.frame_end = frame_i;
    const gnss::SppSolution fix = spp.solve(g.epoch);
    if (fix.valid) last_rx = fix.position_ecef;
    if (last_rx) in.meas = builder.build(g.epoch, *last_rx);
    s.gnss.push_back(std::move(in));
  }
  return s;
}

}  // namespace imgiv::bench
