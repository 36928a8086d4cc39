#include "yaw_unobservable_solution.h"

#include <cmath>
#include <string>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/core/geodesy.h"

namespace imgiv::app {
using estimator::EpochResult;
using estimator::EpochStatus;

gnss::SppOptions yawUnobservableSppOptions(const estimator::IntegrityOptions& integrity) {
  gnss::SppOptions o;
  o.raim.p_fa = integrity.p_fa;
  o.raim.p_hmi = integrity.perEpochRisk().p_hmi;
  o.raim.enabled = integrity.exclusion;
  return o;
}

bool waitsForYaw(const EpochResult& r) {
  return r.status == EpochStatus::kNotInitialized && r.reason.rfind("no IMU", 0) != 0;
}

namespace {
// The SPP's RAIM as the epoch's integrity report: one gnss block test, the HPL/VPL as bounds.
estimator::IntegrityReport raimReport(const gnss::SppSolution& spp, const estimator::IntegrityOptions& io) {
  estimator::IntegrityReport ir;
  ir.evaluated = true;
  ir.reason = "SPP RAIM (yaw unobservable)";
  const bool test_failed = spp.integrity_available && spp.test_statistic > spp.threshold;
  estimator::BlockTestReport test{"gnss", spp.test_statistic, spp.threshold, spp.dof, test_failed};
  ir.tests = {test};
  ir.first_tests = {test};
  ir.first_tests[0].failed = test_failed || !spp.excluded.empty();
  ir.fault_detected = ir.first_tests[0].failed;
  ir.fault_remaining = test_failed;
  for (const gnss::SatelliteId& s : spp.excluded) ir.excluded.push_back("gnss:" + s.toString());
  ir.num_satellites = spp.num_used;
  ir.hpeb = spp.hpl;
  ir.vpeb = spp.vpl;
  ir.available = spp.valid && spp.integrity_available && !test_failed && spp.hpl <= io.hal_m && spp.vpl <= io.val_m;
  return ir;
}
}  // namespace

bool answeredBeforeYawAlignment(const EpochResult& r) { return r.reason.rfind(kYawUnobservablePrefix, 0) == 0; }

bool answerWithSpp(const gnss::SppSolution& spp, const Eigen::Vector3d& origin_ecef,
                   const estimator::IntegrityOptions& io, EpochResult& r) {
  if (spp.num_used == 0 || !spp.position_ecef.allFinite() || spp.position_ecef.norm() < 1e6) return false;
  const std::string why = r.reason;
  r.status = EpochStatus::kDegraded;
  // No commas: epochs.csv quotes the reason, but its simplest readers split on every comma.
  r.reason = std::string(kYawUnobservablePrefix) + " SPP with RAIM (" + why + ")";
  if (!spp.valid) r.reason += "; SPP: " + spp.status;
  r.has_position = true;
  r.keyframe = false;
  r.satellites = spp.num_used;
  r.position_ecef = spp.position_ecef;
  r.position_enu = geodesy::ecefToEnu(spp.position_ecef, origin_ecef);
  // The SPP's ENU covariance is at its own position; the output origin is metres away.
  r.covariance_enu = spp.covariance_enu;
  if (spp.velocity_valid)
    r.velocity_enu = geodesy::rotationEcefToEnu(geodesy::ecefToGeodetic(spp.position_ecef)) * spp.velocity_ecef;
  if (io.enabled) r.integrity = raimReport(spp, io);
  return true;
}

}  // namespace imgiv::app
