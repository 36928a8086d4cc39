#pragma once
// One satellite at one epoch, everything the pseudorange (eq. 5-6) and Doppler factors need,
// supplied by the GNSS front end. Conventions:
// * Satellite position/velocity: ECEF at the transmission time, in the ECEF axes of the
//   transmission time (i.e. NOT rotated for the Earth's rotation during the signal's
//   flight): the factors add the Sagnac term ω_e/c (x_s y_r − y_s x_r) and its rate
//   (RTKLIB geodist/resdop) unless Options::apply_sagnac is false (then give positions
//   already rotated to the receive-time ECEF axes).
// * Satellite clock: c·δt_sat [m] with the relativistic correction, without the group
//   delay; tgd_m is the group delay of the tracked signal in metres (c·T_GD for GPS L1 C/A,
//   IS-GPS-200 20.3.3.3.3.2), added to the predicted range (so the L1 satellite clock is
//   c·δt_sat − tgd_m). Drift c·δṫ_sat [m/s].
// * Ionosphere and troposphere: slant delays [m], added to the predicted range.
// * Doppler as a range rate [m/s]: range_rate_mps = −λ·D with D the RINEX Doppler [Hz]
//   (positive when the satellite approaches) and λ the carrier wavelength of the signal
//   (per FDMA channel for GLONASS); see rangeRateFromDoppler.
#include <cstdint>

#include <Eigen/Core>

namespace imgiv::factors {

/// Receiver clock index in C(k) = [δt_G, δt_R, δt_E, δt_C].
enum class GnssClock : int { kGps = 0, kGlonass = 1, kGalileo = 2, kBeidou = 3 };

struct SatelliteMeasurement {
  /// A unique integer per satellite (the front end's SatelliteId::toIndex(), 1000·system +
  /// prn); the block id of the factor's rows.
  std::int64_t sat_id = -1;
  /// 0 G, 1 R, 2 E, 3 C: which receiver clock bias the pseudorange uses.
  int system = 0;
  double t_gps_s = 0.0;  // receive epoch, GPS seconds

  Eigen::Vector3d sat_pos_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sat_vel_ecef_mps = Eigen::Vector3d::Zero();
  double sat_clock_bias_m = 0.0;     // c·δt_sat
  double sat_clock_drift_mps = 0.0;  // c·δṫ_sat
  double tgd_m = 0.0;
  double iono_m = 0.0;
  double tropo_m = 0.0;

  double pseudorange_m = 0.0;
  double sigma_pseudorange_m = 1.0;
  /// The correlated parts of the pseudorange error, each a first-order Gauss-Markov process,
  /// for an estimator that carries them as states instead of in sigma_pseudorange_m (σ 0: not
  /// given): this satellite's multipath and ionosphere residual [m at this epoch], and the
  /// receiver's zenith troposphere residual, common to every satellite, which reaches this
  /// pseudorange times troposphere_mapping (1 / sin el). τ: correlation times [s].
  double sigma_multipath_m = 0.0;
  double multipath_tau_s = 15.0;
  double sigma_ionosphere_m = 0.0;
  double ionosphere_tau_s = 1800.0;
  double sigma_troposphere_zenith_m = 0.0;
  double troposphere_mapping = 1.0;
  double troposphere_tau_s = 1800.0;
  bool has_doppler = false;
  double range_rate_mps = 0.0;  // −λ·D
  double sigma_range_rate_mps = 0.1;

  /// −λ·D: the range rate [m/s] of a Doppler D [Hz] (RINEX 3.04 §5.9 sign) at wavelength λ [m].
  static double rangeRateFromDoppler(double doppler_hz, double wavelength_m) {
    return -wavelength_m * doppler_hz;
  }
};

}  // namespace imgiv::factors
