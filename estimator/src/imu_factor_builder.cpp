#include "imgiv/estimator/imu_factor_builder.h"

#include "imgiv/core/key.h"
#include "imgiv/core/rot3.h"
#include "imgiv/factors/imu_factor.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;
using Vector6 = Eigen::Matrix<double, 6, 1>;

ImuFactorBuilder::ImuFactorBuilder(const factors::ImuParams& params)
    : params_(std::make_shared<factors::ImuParams>(params)) {}

factors::ImuPreintegration ImuFactorBuilder::preintegrate(std::uint64_t from, double t_from, const Values& values,
                                                          double t) {
  const Revision bias_stamp = values.revision(B(from));
  if (!running_ || running_keyframe_ != from || running_bias_ != bias_stamp || running_->startTime() != t_from) {
    running_ = std::make_unique<factors::RunningPreintegration>(params_, values.at<Vector6>(B(from)), t_from);
    running_keyframe_ = from;
    running_bias_ = bias_stamp;
  }
  return running_->until(samples_, t);
}

void ImuFactorBuilder::addKeyframe(std::uint64_t i, std::uint64_t k, double t, factors::ImuPreintegration pim,
                                   WindowUpdate& update) const {
  const Vector6 bias_i = update.at<Vector6>(B(i));
  Eigen::Vector3d p_j, v_j;
  Rot3 R_j;
  pim.predict(update.at<Eigen::Vector3d>(P(i)), update.at<Rot3>(Q(i)), update.at<Eigen::Vector3d>(V(i)), bias_i, &p_j,
              &R_j, &v_j);
  update.insert(P(k), p_j, t);
  update.insert(Q(k), R_j, t);
  update.insert(V(k), v_j, t);
  update.insert(B(k), bias_i, t);
  update.add(std::make_shared<factors::ImuFactor>(P(i), Q(i), V(i), B(i), P(k), Q(k), V(k), B(k), std::move(pim),
                                                  static_cast<std::int64_t>(k)),
             k);
}

int ImuFactorBuilder::reintegrateMoved(const FactorGraph& graph, const Values& values) const {
  int reintegrated = 0;
  for (const Factor::shared_ptr& f : graph.slots()) {
    auto* imu = dynamic_cast<factors::ImuFactor*>(f.get());
    if (!imu) continue;  // an excluded IMU factor (ExcludedFactor) keeps its rows as they are
    const Key b_i = imu->keys()[3];
    if (values.exists(b_i) && imu->reintegrateIfNeeded(values.at<Vector6>(b_i))) ++reintegrated;
  }
  return reintegrated;
}

void ImuFactorBuilder::trim(double t_keep) {
  std::size_t n = 0;
  while (n + 1 < samples_.size() && samples_[n + 1].t_s < t_keep) ++n;
  if (n > 1000) samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(n));
}

}  // namespace imgiv::estimator
