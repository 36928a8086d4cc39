#pragma once
// Receiver clock dynamics between keyframes i and j (Δt = t_j − t_i), the two-state clock
// model of GNSS receivers (bias random walk with a drift, drift random walk; Brown & Hwang,
// "Introduction to Random Signals and Applied Kalman Filtering", 4th ed., §9.3):
//   ClockBiasFactor:  e = δt_j − δt_i − ḋt_i Δt · 1₄   (4 rows, one per system G R E C,
//                     all sharing the one drift), keys C_i (Vector4 [m]), C_j, D_i (Vector1 [m/s])
//   ClockDriftFactor: e = ḋt_j − ḋt_i                  (1 row), keys D_i, D_j
//   InterSystemBiasPriorFactor: e_r = (δt_k[s_r] − δt_k[ref]) − (prior[s_r] − prior[ref])
//                     (a row per listed system s_r), key C_k: a loose prior on the offsets
//                     from an observed system's clock of the clocks no pseudorange of
//                     keyframe k reaches (GnssFactorBuilder::addEpoch)
// Units are metres and metres per second (clock × c). These are process models, not
// measurements that can fail: their rows belong to SensorBlock::kOther (block id: the
// index of keyframe i), so the integrity monitor does not test them as a sensor.
#include <memory>
#include <vector>

#include "imgiv/core/factor.h"

namespace imgiv::factors {

using Vector4 = Eigen::Matrix<double, 4, 1>;
using Vector1 = Eigen::Matrix<double, 1, 1>;

class ClockBiasFactor : public Factor {
 public:
  /// noise: 4 rows (e.g. ClockBiasFactor::noiseFromDensities).
  ClockBiasFactor(Key c_i, Key c_j, Key d_i, double dt_s, NoiseModel::shared_ptr noise,
                  std::int64_t block_id = -1);
  /// σ = sqrt(q_b Δt + q_d Δt³/3): bias white frequency noise q_b [m²/s] plus the drift
  /// random walk q_d [m²/s³] integrated over Δt (the diagonal of the two-state model's Q).
  static NoiseModel::shared_ptr noiseFromDensities(double q_bias_m2_per_s,
                                                   double q_drift_m2_per_s3, double dt_s);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;
  double dt() const { return dt_; }

 private:
  double dt_;
};

class ClockDriftFactor : public Factor {
 public:
  ClockDriftFactor(Key d_i, Key d_j, NoiseModel::shared_ptr noise, std::int64_t block_id = -1);
  /// σ = sqrt(q_d Δt), q_d [m²/s³].
  static NoiseModel::shared_ptr noiseFromDensity(double q_drift_m2_per_s3, double dt_s);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;
};

/// A loose prior on the inter-system biases δt[s] − δt[reference] of a keyframe's clock vector
/// (systems and reference: indices into G R E C), rows in SensorBlock::kPrior. A clock no
/// pseudorange reaches is tied to the other keyframes only by the ClockBiasFactor chain; this
/// gives it the little information that keeps the window's system full rank. On the offset
/// from an observed clock, not on the clock itself: both follow the one drift, so the prior
/// says nothing of the drift, whatever the drift its mean was predicted with.
class InterSystemBiasPriorFactor : public Factor {
 public:
  InterSystemBiasPriorFactor(Key c_k, std::vector<int> systems, int reference, const Vector4& prior, double sigma_m);
  const std::vector<int>& systems() const { return systems_; }
  int reference() const { return reference_; }

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;

 private:
  std::vector<int> systems_;
  int reference_;
  Vector4 prior_;
};

}  // namespace imgiv::factors
