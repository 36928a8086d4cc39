#pragma once
// The pre-integration from one keyframe to a sequence of later and later epochs, each the same
// (bit for bit) as ImuPreintegration::addSamplesBetween(stream, t_i, t_j) from scratch, with
// every stream sample integrated once: the samples strictly inside [t_i, t_j) that are also
// inside every later interval are kept integrated, and only the new ones and the sample
// interpolated at t_j are added for the next epoch. (Integrating from t_i at every epoch made
// the epochs between keyframes quadratic in the keyframe interval.)
#include <memory>
#include <vector>

#include "imgiv/factors/imu_preintegration.h"

namespace imgiv::factors {

class RunningPreintegration {
 public:
  /// From t_i with the linearization bias bias_hat; nothing integrated yet.
  RunningPreintegration(std::shared_ptr<const ImuParams> params, const Vector6& bias_hat, double t_i);

  /// The pre-integration over [t_i, t_j] of a time-ordered stream. A t_j before the last
  /// call's starts the integration over. Throws std::invalid_argument as addSamplesBetween
  /// does (then nothing changed).
  ImuPreintegration until(const std::vector<ImuSample>& stream, double t_j);

  double startTime() const { return t_i_; }
  const Vector6& biasHat() const { return prefix_.biasHat(); }

 private:
  std::shared_ptr<const ImuParams> params_;
  ImuPreintegration prefix_;  // the start sample and the inner samples added so far
  double t_i_;
  double last_t_j_;
};

}  // namespace imgiv::factors
