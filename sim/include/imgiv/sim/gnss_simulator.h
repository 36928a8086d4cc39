#pragma once
// GnssSimulator: pseudorange, Doppler and C/N0 of a single-frequency multi-GNSS receiver (the
// F9P of the paper's rig) along the trajectory. For receiver time tag t_r (a multiple of 1/rate)
// and true reception time t_R = t_r - δt_r:
//   t_T  = t_R - τ,  τ iterated to 1e-12 s on  τ c = |r_s(t_T) - r_R(t_R)| + Sagnac
//   P    = ρ + c(δt_r + ISB_sys) - c δt_s(t_T) + TGD_code + T + I + m + ε       [m]
//   D    = -(ρ̇ + c(δṫ_r - δṫ_s) + ε_D) / λ                                    [Hz]
// ρ: geometric range with Sagnac (gnss::geometricRange); δt_s: broadcast satellite clock with
// the relativistic term (gnss::computeSatelliteState), TGD_code: broadcast group delay as
// gnss::groupDelayMeters subtracts it; T = Saastamoinen (gnss) + a zenith residual
// (first-order Gauss-Markov, σ tropo_zenith_residual_m, τ tropo_correlation_s) / sin(el);
// I = Klobuchar (gnss, scaled to the carrier) · (1 + a per-satellite relative residual, GM σ
// iono_relative_residual, τ iono_correlation_s); m = multipath: per-satellite GM of unit
// variance, correlation time multipath_correlation_s, scaled by multipath_sigma_m / sin(el);
// ε: white, σ² = code_sigma_a² + code_sigma_b² / sin²(el); ε_D likewise with doppler_sigma_*.
// Receiver clock: bias and drift (two-state random walk: white frequency noise q_bias [s²/s],
// random-walk frequency q_drift [s²/s³]), one inter-system bias per constellation (GPS = 0).
// A satellite is observed when above the elevation mask and its line of sight from the
// antenna is not blocked by the scene's stands, buildings or trees.
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/geodesy.h"
#include "imgiv/gnss/gnss_time.h"
#include "imgiv/gnss/navigation_data.h"
#include "imgiv/gnss/observation.h"
#include "imgiv/sim/scene.h"
#include "imgiv/sim/trajectory.h"

namespace imgiv::sim {

struct GnssNoiseModel {
  double rate_hz = 10.0;
  double elevation_mask_deg = 10.0;
  double code_sigma_a_m = 0.25;
  double code_sigma_b_m = 0.25;
  double multipath_sigma_m = 0.30;        // at zenith; / sin(el)
  double multipath_correlation_s = 15.0;
  double doppler_sigma_a_mps = 0.03;
  double doppler_sigma_b_mps = 0.03;
  double tropo_zenith_residual_m = 0.03;
  double tropo_correlation_s = 1800.0;
  double iono_relative_residual = 0.15;
  double iono_correlation_s = 1800.0;
  double cn0_zenith_dbhz = 47.0;          // C/N0 = zenith - span·(1 - sin el) + N(0, 1)
  double cn0_span_dbhz = 15.0;
  double cn0_sigma_dbhz = 1.0;
  // Receiver clock (TCXO-like)
  double clock_bias0_max_s = 5e-5;        // initial bias uniform in ±
  double clock_drift0_max_sps = 5e-8;     // initial drift uniform in ±
  double clock_q_bias = 1e-19;            // s²/s
  double clock_q_drift = 1e-20;           // s²/s³
  double isb_sigma_s[4] = {0.0, 3e-8, 1e-8, 2e-8};  // G, R, E, C inter-system bias σ
  bool use_troposphere = true;
  bool use_ionosphere = true;

  /// All random terms switched off (noise, multipath, residuals, clock noise), for tests.
  static GnssNoiseModel noiseFree();
};

/// What went into one observation (for tests and diagnostics).
struct GnssObservationTruth {
  gnss::SatelliteId sat;
  double elevation_rad = 0, azimuth_rad = 0;
  double geometric_range_m = 0;   // with Sagnac
  double receiver_clock_m = 0;    // c(δt_r + ISB)
  double satellite_clock_m = 0;   // c δt_s (relativity included)
  double group_delay_m = 0;
  double tropo_model_m = 0, tropo_residual_m = 0;
  double iono_model_m = 0, iono_residual_m = 0;
  double multipath_m = 0, white_m = 0;
  double fault_m = 0;
  double wavelength_m = 0;         // of the carrier (Doppler in Hz = -range rate / wavelength)
  double range_rate_mps = 0;      // dρ/dt incl. Sagnac rate and c(δṫ_r - δṫ_s), noise-free
  Eigen::Vector3d sat_position_ecef = Eigen::Vector3d::Zero();
};

struct GnssEpochSim {
  gnss::ObservationEpoch epoch;            // as written to RINEX (C1C/C2I, D1C/D2I, S1C/S2I)
  std::vector<GnssObservationTruth> truth; // same order as epoch.satellites
  double t_s = 0;                          // tag time from the scenario's start
  double clock_bias_s = 0, clock_drift_sps = 0;  // receiver clock (GPS time scale) at the tag
  Eigen::Vector3d antenna_ecef = Eigen::Vector3d::Zero();  // at t_R
};

struct GnssSimulation {
  gnss::ObservationHeader header;
  std::vector<GnssEpochSim> epochs;
  double isb_s[4] = {0, 0, 0, 0};
  std::int64_t blocked_observations = 0;  // above the mask but behind a stand, building or tree
};

struct GnssSimulationInput {
  const Trajectory* trajectory = nullptr;
  const Scene* scene = nullptr;             // for blocked lines of sight (may be null)
  const gnss::NavigationData* nav = nullptr;
  gnss::GnssTime start;                     // GPS time of t = 0
  geodesy::Geodetic origin;                    // of the w (ENU) frame
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();  // antenna in the body frame
  GnssNoiseModel noise;
  std::uint64_t seed = 1;
};

/// The pseudorange/Doppler code pair of each system: G/R/E "1C", C "2I" (B1I).
const char* gnssSignalCode(gnss::GnssSystem system);

GnssSimulation simulateGnss(const GnssSimulationInput& input);

/// Adds `offset_m(sat, t_s)` (metres of range) to the pseudoranges (doppler = false) or range
/// rates (true) of the epochs; returns the number of measurements changed.
std::int64_t applyGnssFault(GnssSimulation* sim, bool doppler,
                            const std::function<double(const gnss::SatelliteId&, double)>& offset_m);

/// A GNSS outage: every satellite observation of the epochs with start_s <= t_s < end_s is
/// removed (the epochs stay, with no satellite, as a receiver that tracks nothing reports
/// them); returns the number of observations removed.
std::int64_t applyGnssOutage(GnssSimulation* sim, double start_s, double end_s);

}  // namespace imgiv::sim
