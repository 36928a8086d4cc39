#pragma once
// From a RINEX observation epoch to the corrected SatelliteMeasurements of the factors: SPP's
// correction chain (gnss/pseudorange_corrections.h: satellite state at transmission
// t_tx = t_rx − P/c − dt_sat, TGD of the code, Klobuchar ionosphere and Saastamoinen
// troposphere at an approximate receiver position), elevation mask, and the σ of each
// pseudorange and range rate.
//
// Noise model (what the simulator's errors justify; sim/src/gnss_simulator.cpp, config.yaml):
//   white code noise           σ_w² = a² + b²/sin²el + c·10^(−C/N0/10)   (independent at every epoch;
//                              the C/N0 term, the DLL tracking jitter's 1/(C/N0) law, when c > 0
//                              and the epoch has the code's S observable, in dB-Hz)
//   multipath                  σ_mp/sin el, Gauss-Markov, τ = 15 s
//   troposphere residual       σ_T/sin el (zenith σ_T), τ = 1800 s
//   ionosphere residual        r_I · I_Klobuchar, τ = 1800 s
// The estimator weights each keyframe's pseudorange as if independent, but consecutive
// keyframes (0.5 s apart) see the correlated errors almost unchanged, and the window plus its
// marginalization prior accumulate them: the Doppler-derived velocities (~1 cm/s) tie the
// keyframe positions together, so the smoother's memory is far longer than the window and
// n keyframes of one error realization weighted as independent shrink its variance n-fold.
// For a first-order Gauss-Markov error of correlation time τ sampled at f, the mean over
// T ≫ τ has variance σ² 2τ/T, not σ²/(fT): weighting the samples as independent is right
// only after scaling their variance by n = 2τ f. So
//   σ² = σ_w² + n_mp σ_mp²/sin²el + n_atm (σ_T²/sin²el + (r_I I)²),
// n_mp = 2 · 15 s · 2 Hz = 60 for the multipath. For the atmosphere (τ = 1800 s, 2τf = 7200)
// the smoother's memory, not τ, bounds the accumulation; n_atm = 1000 (500 s) was chosen on
// the 1500 s sports field (seed 1) by the consistency mean eᵀP⁻¹e of the 3-D position error:
// 3.3 with (n_mp, n_atm) = (60, 1000), 7.1 with (60, 300) (and 22 on the 120 s run with the
// naive n = 10 for both), while the mean horizontal error stays 0.54-0.60 m: it is
// the atmosphere bias that SPP shares (SPP's mean ENU error over that run: −0.57, −0.09, +1.02 m).
// The alternative the estimator uses by default (EstimatorOptions::gnss_error_states): the
// multipath and ionosphere residual of each satellite and the receiver's zenith troposphere
// residual as Gauss-Markov states, with the white σ_w alone on the pseudorange; the builder
// fills sigma_multipath_m, sigma_ionosphere_m, sigma_troposphere_zenith_m (with the mapping
// 1/sin el) and the correlation times for it.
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
  /// c of the C/N0 term of σ_w² [m²·Hz]; 0: no C/N0 term (the simulator's model has none).
  double code_cn0_coefficient_m2hz = 0.0;
  /// A pseudorange whose code's C/N0 is below this [dB-Hz] is not used (as SPP's cn0_mask_dbhz,
  /// gnss/spp.h; a code without C/N0 is kept); 0: no mask.
  double cn0_mask_dbhz = 0.0;
  double multipath_sigma_m = 0.3;
  double tropo_zenith_sigma_m = 0.03;
  double iono_relative_sigma = 0.15;
  /// Correlation times of the multipath, the ionosphere and the troposphere residuals [s].
  double multipath_tau_s = 15.0;
  double iono_tau_s = 1800.0;
  double tropo_tau_s = 1800.0;
  /// Variance factors of the correlated errors in sigma_pseudorange_m (the inflation model
  /// above); 0 when the estimator carries them as states (EstimatorOptions::gnss_error_states).
  double correlated_inflation = 60.0;     // multipath (τ = 15 s): 2τ f at f = 2 Hz
  double atmosphere_inflation = 1000.0;   // troposphere and ionosphere residuals (τ = 1800 s)
  double doppler_sigma_a_mps = 0.03;
  double doppler_sigma_b_mps = 0.03;
  double glonass_factor = 1.0;  // σ scale for GLONASS
};

/// The noise of a real u-blox-class receiver (single-frequency code, TCXO), the defaults of a
/// recorded GNSS (config.yaml gnss.source: recorded) where gnss.receiver_noise does not state a
/// value: an assumption, not a calibration of any receiver. Code σ_w² = 0.3² + 0.3²/sin²el
/// (RTKLIB's single-point default, error ratio 100 × 0.003 m) + 7900·10^(−C/N0/10) m² (0.5 m at
/// 45 dB-Hz, 1.3 m at 35 dB-Hz); C/N0 mask 35 dB-Hz; multipath 1 m/sin el, τ 60 s;
/// Saastamoinen residual 0.3 m zenith and Klobuchar residual 50 % (RTKLIB's), τ 1800 s; Doppler
/// 0.1 m/s (a and b); elevation mask 15° (SPP's, gnss/spp.h).
/// The mask and τ are measured on the urban static F9P recording (docs/gnss.md, "Pseudorange
/// errors of a recorded receiver"): below 35 dB-Hz the pseudoranges are non-line-of-sight,
/// biased by tens of metres for minutes, which no Gauss-Markov σ of a few metres states; above
/// it, a satellite's error keeps a part correlated over the minutes a static receiver sees it,
/// which τ 15 s would average away.
GnssNoiseOptions recordedReceiverNoise();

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
