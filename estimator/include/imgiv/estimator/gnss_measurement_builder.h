#pragma once
// From a RINEX observation epoch to the corrected SatelliteMeasurements of the factors:
// satellite state at transmission (RTKLIB pntpos: t_tx = t_rx − P/c − dt_sat), TGD of the
// code, Klobuchar ionosphere and Saastamoinen troposphere at an approximate receiver position,
// elevation mask, and the σ of each pseudorange and range rate.
//
// Noise model (what the simulator's errors justify; sim/src/gnss_simulator.cpp, config.yaml):
//   white code noise           σ_w² = a² + b²/sin²el              (independent at every epoch)
//   multipath                  σ_mp/sin el, Gauss-Markov, τ = 15 s
//   troposphere residual       σ_T/sin el (zenith σ_T), τ = 1800 s
//   ionosphere residual        r_I · I_Klobuchar, τ = 1800 s
// The estimator weights each keyframe's pseudorange as if independent, but consecutive
// keyframes (0.5 s apart) see the correlated errors almost unchanged, and the window plus its
// marginalization prior accumulate them: the Doppler-derived velocities (~1 cm/s) tie the
// keyframe positions together, so the smoother's memory is far longer than the window and
// n keyframes of one error realization weighted as independent shrink its variance n-fold.
// So the correlated part is inflated by correlated_inflation = n, the number of keyframes
// that share one realization within that memory:
//   σ² = σ_w² + n (σ_mp² + σ_T²)/sin²el + n (r_I I)².
// Default n = 100 (50 s at 2 Hz, a few multipath correlation times; the 1800 s atmosphere
// residuals are then still under-weighted as biases). Measured on the sports field, 120 s,
// seed 1: mean eᵀP⁻¹e = 22 with n = 10, 10 with 30, 4.3 with 100, 2.0 with 300, while the
// horizontal error stays 0.51-0.56 m: the error is the slowly varying atmosphere bias.
// Range rate: σ_d² = a_d² + b_d²/sin²el, white.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "imgiv/factors/satellite_measurement.h"
#include "imgiv/gnss/navigation_data.h"
#include "imgiv/gnss/observation.h"

namespace imgiv::estimator {

struct GnssNoiseOptions {
  double elevation_mask_deg = 10.0;
  double code_sigma_a_m = 0.25;
  double code_sigma_b_m = 0.25;
  double multipath_sigma_m = 0.3;
  double tropo_zenith_sigma_m = 0.03;
  double iono_relative_sigma = 0.15;
  double correlated_inflation = 100.0;
  double doppler_sigma_a_mps = 0.03;
  double doppler_sigma_b_mps = 0.03;
  double glonass_factor = 1.0;  // σ scale for GLONASS
};

class GnssMeasurementBuilder {
 public:
  /// nav must outlive the builder.
  GnssMeasurementBuilder(const gnss::NavigationData& nav, const gnss::ObservationHeader& header,
                         GnssNoiseOptions options = {});
  /// rx_ecef: an approximate receiver position (an SPP fix) for the elevation and the
  /// atmospheric models. Satellites without ephemeris, below the mask or without the code are skipped.
  std::vector<factors::SatelliteMeasurement> build(const gnss::ObservationEpoch& epoch,
                                                   const Eigen::Vector3d& rx_ecef) const;

 private:
  const gnss::NavigationData& nav_;
  gnss::ObservationHeader header_;
  GnssNoiseOptions opt_;
  std::map<gnss::GnssSystem, std::string> codes_;
};

}  // namespace imgiv::estimator
