#pragma once
// The GNSS part of the window: at each keyframe, a pseudorange factor per satellite (with its
// correlated error states, gnss_error_states.h, when the measurement carries their σ and τ and
// error states are on) and a Doppler factor where there is a Doppler; between consecutive
// keyframes, the receiver clock's bias and drift process factors; at a keyframe whose epoch has
// no pseudorange of a constellation, a loose prior on that constellation's clock offset from
// an observed one (GnssFactorOptions::unobserved_clock_sigma_m). A GNSS epoch between keyframes
// (EstimatorOptions::gnss_between_keyframes) gets the same factors on the earlier keyframe's
// states through the IMU (factors/imu_propagated_gnss_factors.h), its error terms those of
// that keyframe (GnssErrorStates::termsBetween).
#include <cstdint>
#include <memory>
#include <vector>

#include "imgiv/core/key.h"
#include "imgiv/estimator/gnss_error_states.h"
#include "imgiv/estimator/window_update.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/gnss_receiver_model.h"
#include "imgiv/factors/imu_preintegration.h"
#include "imgiv/factors/satellite_measurement.h"

namespace imgiv::estimator {

struct GnssFactorOptions {
  /// The correlated pseudorange errors as Gauss-Markov states (EstimatorOptions::gnss_error_states).
  bool error_states = true;
  GnssErrorStates::Options error_state_options;
  /// Receiver clock process noise (two-state model) in m²/s and m²/s³.
  double clock_q_bias_m2_per_s = 1.0;
  double clock_q_drift_m2_per_s3 = 0.1;
  /// σ [m] of the prior on the offset of a clock of C(k) (G R E C) that no pseudorange of
  /// keyframe k reaches from the first clock one does reach (factors::InterSystemBiasPriorFactor),
  /// at the offset C(k) starts from. Without it such a clock (GLONASS, Galileo, BeiDou of a
  /// GPS-only receiver) is tied to the window only by the clock links, whose process noise
  /// grows as q_b Δt + q_d Δt³/3 (324 m² a link at 30 s with a TCXO's q): the marginalization
  /// prior's information on it falls below its eigenvalue cut (10⁻¹² of its largest), the
  /// direction is dropped, and the window is rank deficient. 1 km is no information on a clock
  /// no row reads, and none on the drift (both clocks of the offset follow it); 1/σ² stays
  /// above the solver's pivot tolerance (10⁻¹² of a column's diagonal, 2/(q_b Δt) from the
  /// links) for links down to Δt = 0.1 s with the default q_b.
  double unobserved_clock_sigma_m = 1000.0;
};

class GnssFactorBuilder {
 public:
  explicit GnssFactorBuilder(GnssFactorOptions options)
      : opt_(options), error_states_(options.error_state_options) {}

  /// The factors of keyframe k's GNSS epoch (time t) on P(k), V(k), C(k), D(k), Y(0), and the
  /// error states they need (new variables of the update, without timestamps, with their
  /// prediction: leavingStates decides when they leave); clock_k, the value C(k) is inserted
  /// with, gives the mean of the loose prior on the offsets of its clocks no pseudorange of
  /// meas reaches.
  void addEpoch(std::uint64_t k, double t, const std::vector<factors::SatelliteMeasurement>& meas,
                const factors::EcefAnchor& anchor, const factors::Vector4& clock_k, WindowUpdate& update);
  /// The factors of the GNSS epoch at t between keyframe i (at t_i) and the next, on keyframe
  /// i's P Q V B C D and Y(0) through pim (the pre-integration from t_i to t), as sensor
  /// factors of keyframe i.
  void addBetweenEpoch(std::uint64_t i, double t_i, double t, const std::vector<factors::SatelliteMeasurement>& meas,
                       const factors::EcefAnchor& anchor, std::shared_ptr<const factors::ImuPreintegration> pim,
                       WindowUpdate& update);
  /// The clock bias and drift process factors from keyframe i to k, dt apart.
  void addClockLinks(std::uint64_t i, std::uint64_t k, double dt, WindowUpdate& update) const;
  /// The error states to marginalize when the keyframes before `oldest` leave at time t_now
  /// (GnssErrorStates::leaving), for WindowUpdate::marginalize.
  std::vector<Key> leavingStates(std::uint64_t oldest, double t_now) { return error_states_.leaving(oldest, t_now); }

 private:
  GnssFactorOptions opt_;
  GnssErrorStates error_states_;
  // Scratch: the error states' new process factors and new states.
  std::vector<Factor::shared_ptr> links_;
  Values new_states_;
};

}  // namespace imgiv::estimator
