#pragma once
// The correlated pseudorange errors as states (EstimatorOptions::gnss_error_states):
//   z = h(x) + σ_mp(t) m_{s,k} + σ_a(t) a_{s,j} + ε,   ε white (σ_w),
// m_{s,k} the multipath of satellite s at keyframe k, a_{s,j} its atmosphere residual, one
// state per block j of keyframes, both in units of their epoch's σ (σ_mp = σ_mp0 / sin el,
// σ_a from the model delays). Both are unit first-order Gauss-Markov processes (the
// simulator's model, docs/dataset-format.md): x(t + Δt) = φ x(t) + w, φ = exp(−Δt/τ),
// var w = 1 − φ²; the first state of a satellite has the stationary prior N(0, 1).
#include <memory>

#include "imgiv/core/factor.h"
#include "imgiv/factors/pseudorange_factor.h"

namespace imgiv::estimator {

/// The pseudorange factor plus the two error states: e = e_pr(x) + σ_mp m + σ_a a. Rows: the wrapped
/// factor's (SensorBlock::kGnss, satellite id), noise its σ (the white part).
class CorrelatedPseudorangeFactor : public Factor {
 public:
  /// The states are unit-variance processes; scale_multipath_m and scale_atmosphere_m are the
  /// epoch's σ [m] that turns them into metres of range (σ_mp / sin el; the atmosphere σ of
  /// GnssMeasurementBuilder), as the errors are simulated and as they behave: the satellite's
  /// relative model error persists while the slant delay it scales changes with elevation.
  CorrelatedPseudorangeFactor(std::shared_ptr<const factors::PseudorangeFactor> pseudorange, Key multipath,
                              Key atmosphere, double scale_multipath_m = 1.0, double scale_atmosphere_m = 1.0);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;

  const factors::PseudorangeFactor& pseudorange() const { return *pr_; }
  /// The σ [m] of the unit multipath and atmosphere states in this pseudorange.
  double multipathScale() const { return scale_multipath_m_; }
  double atmosphereScale() const { return scale_atmosphere_m_; }

 private:
  std::shared_ptr<const factors::PseudorangeFactor> pr_;
  std::size_t n_pr_keys_;
  double scale_multipath_m_, scale_atmosphere_m_;
};

/// e = x_j − φ x_i (Vector1 states), σ = σ_x √(1 − φ²). Rows: SensorBlock::kGnss, satellite id.
class GaussMarkovFactor : public Factor {
 public:
  GaussMarkovFactor(Key x_i, Key x_j, double phi, double sigma_process, std::int64_t satellite_id);
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;

 private:
  double phi_;
};

/// e = x (Vector1), σ the stationary σ: the first state of a satellite's process.
class StationaryPriorFactor : public Factor {
 public:
  StationaryPriorFactor(Key x, double sigma, std::int64_t satellite_id);
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;
};

}  // namespace imgiv::estimator
