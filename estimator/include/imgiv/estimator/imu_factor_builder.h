#pragma once
// The IMU part of the window: the samples buffered since shortly before the newest keyframe,
// the pre-integration from the newest keyframe continued from epoch to epoch (each sample is
// integrated once while the keyframe and its bias estimate stay the same), and each new
// keyframe's ImuFactor with its P Q V B predicted from the keyframe before.
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/revision.h"
#include "imgiv/core/values.h"
#include "imgiv/estimator/window_update.h"
#include "imgiv/factors/imu_preintegration.h"
#include "imgiv/factors/running_preintegration.h"

namespace imgiv::estimator {

class ImuFactorBuilder {
 public:
  explicit ImuFactorBuilder(const factors::ImuParams& params);

  /// The noise densities and gravity every pre-integration uses.
  const std::shared_ptr<factors::ImuParams>& params() const { return params_; }
  /// The gravity of the window's frame w, once the initializer has aligned it.
  void setGravity(const Eigen::Vector3d& gravity_w) { params_->gravity_w = gravity_w; }

  /// Appends a sample (time-ordered: the input guard has checked it).
  void addSample(const factors::ImuSample& sample) { samples_.push_back(sample); }
  /// The last sample, or nullptr before the first.
  const factors::ImuSample* lastSample() const { return samples_.empty() ? nullptr : &samples_.back(); }

  /// The pre-integration from keyframe `from` (at t_from) to t, about the bias estimate B(from)
  /// in values; continued from the last call's while the keyframe and the revision of its bias
  /// are the same. Throws std::invalid_argument when the samples do not cover [t_from, t].
  factors::ImuPreintegration preintegrate(std::uint64_t from, double t_from, const Values& values, double t);
  /// Keyframe k: its P Q V B (timestamp t) predicted from keyframe i's by pim, and the
  /// ImuFactor between them (a sensor factor of keyframe k, block id k), into update.
  void addKeyframe(std::uint64_t i, std::uint64_t k, double t, factors::ImuPreintegration pim,
                   WindowUpdate& update) const;
  /// Re-integrates every ImuFactor of graph whose B_i in values has moved past ImuParams'
  /// thresholds from the bias it was integrated about (ImuFactor::reintegrateIfNeeded); returns
  /// how many. Call between two window solves, never inside one (each solve's cost stays fixed).
  int reintegrateMoved(const FactorGraph& graph, const Values& values) const;
  /// Forgets the running pre-integration (the window is started again); the samples stay.
  void forgetKeyframes() { running_.reset(); }
  /// Forgets the samples before t_keep, when more than a thousand are (the buffer is cut
  /// seldom, not at every keyframe).
  void trim(double t_keep);

 private:
  std::shared_ptr<factors::ImuParams> params_;
  std::vector<factors::ImuSample> samples_;
  // The pre-integration from the newest keyframe, the keyframe and the revision of its bias.
  std::unique_ptr<factors::RunningPreintegration> running_;
  std::uint64_t running_keyframe_ = 0;
  Revision running_bias_ = 0;
};

}  // namespace imgiv::estimator
