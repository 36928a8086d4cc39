#pragma once
// Receiver clock dynamics between keyframes i and j (Δt = t_j − t_i), the two-state clock
// model of GNSS receivers (bias random walk with a drift, drift random walk; Brown & Hwang,
// "Introduction to Random Signals and Applied Kalman Filtering", 4th ed., §9.3):
//   ClockBiasFactor:  e = δt_j − δt_i − ḋt_i Δt · 1₄   (4 rows, one per system G R E C,
//                     all sharing the one drift), keys C_i (Vector4 [m]), C_j, D_i (Vector1 [m/s])
//   ClockDriftFactor: e = ḋt_j − ḋt_i                  (1 row), keys D_i, D_j
// Units are metres and metres per second (clock × c). These are process models, not
// measurements that can fail: their rows belong to SensorBlock::kOther (block id: the
// index of keyframe i), so the integrity monitor does not test them as a sensor.
#include <memory>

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

}  // namespace imgiv::factors
