#include "imgiv/factors/running_preintegration.h"

#include <utility>

namespace imgiv::factors {

RunningPreintegration::RunningPreintegration(std::shared_ptr<const ImuParams> params, const Vector6& bias_hat,
                                             double t_i)
    : params_(std::move(params)), prefix_(params_, bias_hat), t_i_(t_i), last_t_j_(t_i) {}

ImuPreintegration RunningPreintegration::until(const std::vector<ImuSample>& stream, double t_j) {
  ImuPreintegration::checkCovers(stream, t_i_, t_j);
  if (t_j < last_t_j_) prefix_ = ImuPreintegration(params_, prefix_.biasHat());  // its inner samples may not be t_j's
  if (prefix_.samples().empty()) prefix_.addStartSample(stream, t_i_);
  // The inner samples of [t_i, t_j] after those already in: for a later t_j' they are inner
  // samples of [t_i, t_j'] too (the same selection rule), so the prefix stays valid.
  prefix_.addInnerSamples(stream, t_i_, t_j);
  last_t_j_ = t_j;
  ImuPreintegration out = prefix_;
  out.addEndSample(stream, t_j);
  return out;
}

}  // namespace imgiv::factors
