// Embedding imgiv's smoother in an application: no dataset folder, no file I/O.
//
// A host (a ROS node, a logger, a receiver's firmware) owns its sensor streams and feeds them
// to estimator::Estimator in time order: every IMU sample, each camera frame as undistorted
// normalized-plane points with track ids, and each GNSS epoch as corrected
// SatelliteMeasurements (GnssMeasurementBuilder turns a RINEX-style epoch into those, given an
// approximate receiver position, here from imgiv's SPP). Each GNSS epoch returns an
// EpochResult: status and reason, ENU position and its covariance, solve time, factor counts.
//
// Here the streams come from the simulator in memory (the sports field, 40 s), so the
// program runs anywhere:   build/examples/embed_estimator [seconds]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "imgiv/estimator/estimator.h"
#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/gnss/spp.h"
#include "imgiv/sim/simulator.h"

using namespace imgiv;

int main(int argc, char** argv) {
  sim::SimulationOptions so;
  so.duration_s = argc > 1 ? std::atof(argv[1]) : 40.0;
  const sim::SimulationResult data = sim::runSimulation(so);

  // Calibration, as an application has it from its own configuration.
  estimator::EstimatorOptions eo;
  const sim::ImuNoiseModel& imu = data.rig.imu_noise_config;
  eo.imu.accel_noise_density = imu.accelerometer_noise_density;
  eo.imu.accel_random_walk = imu.accelerometer_random_walk;
  eo.imu.gyro_noise_density = imu.gyroscope_noise_density;
  eo.imu.gyro_random_walk = imu.gyroscope_random_walk;
  eo.gravity_magnitude = data.gravity_mps2;
  eo.enu_origin_ecef = geodesy::geodeticToEcef(data.origin);  // where the output ENU frame is
  const vision::CameraModel& camera = *data.rig.camera;
  eo.camera.enabled = true;
  eo.camera.T_imu_cam = Pose3(Rot3(Eigen::Matrix3d(camera.R_imu_cam())), camera.t_imu_cam());
  eo.camera.fx = camera.parameters().at(0);
  eo.camera.fy = camera.parameters().at(1);
  eo.camera.sigma_px = camera.sigmaPx();
  estimator::Estimator est(eo);

  // GNSS: corrections from the broadcast ephemerides; the correlated errors are window states.
  estimator::GnssNoiseOptions go;
  go.correlated_inflation = go.atmosphere_inflation = 0.0;
  const estimator::GnssMeasurementBuilder builder(data.nav, data.gnss.header, go);
  gnss::SppSolver spp(data.nav, data.gnss.header);

  std::size_t imu_i = 0, feat_i = 0;
  int printed = 0;
  for (const sim::GnssEpochSim& g : data.gnss.epochs) {
    const double t = g.epoch.time.gpsSeconds();
    // IMU samples up to the first one at or after the epoch (pre-integration interpolates at t).
    while (imu_i < data.imu.samples.size() && (imu_i == 0 || data.imu.samples[imu_i - 1].t_ns * 1e-9 < t)) {
      const sim::ImuSample& s = data.imu.samples[imu_i++];
      est.addImu(factors::ImuSample{s.t_ns * 1e-9, s.accel, s.gyro});
    }
    // Camera frames up to the epoch: pixels lifted to the unit plane by the camera model.
    while (feat_i < data.features.size() && data.features[feat_i].t_ns * 1e-9 <= t + 0.01) {
      const std::int64_t t_ns = data.features[feat_i].t_ns;
      std::vector<estimator::FeatureObservation> frame;
      for (; feat_i < data.features.size() && data.features[feat_i].t_ns == t_ns; ++feat_i) {
        Eigen::Vector2d xy;
        if (camera.liftToUnitPlane(data.features[feat_i].uv, &xy)) frame.push_back({data.features[feat_i].feature_id, xy});
      }
      est.addFeatures(t_ns * 1e-9, frame);
    }
    const gnss::SppSolution fix = spp.solve(g.epoch);
    if (!fix.valid) continue;  // no approximate position yet for the atmospheric models
    const std::optional<estimator::EpochResult> r = est.addGnss(t, builder.build(g.epoch, fix.position_ecef));
    if (!r || !r->keyframe || ++printed % 10 != 0) continue;
    std::printf("t %8.1f s  %-15s ENU %8.2f %8.2f %6.2f m  sigma E/N/U %.2f %.2f %.2f m  %5.1f ms  %s\n",
                g.t_s, estimator::toString(r->status), r->position_enu.x(), r->position_enu.y(), r->position_enu.z(), std::sqrt(r->covariance_enu(0, 0)),
                std::sqrt(r->covariance_enu(1, 1)), std::sqrt(r->covariance_enu(2, 2)), r->solve_time_s * 1e3, r->reason.c_str());
  }
  return est.initialized() ? 0 : 1;
}
