#include "imgiv/estimator/imu_sample_steps.h"

#include <stdexcept>

#include "imgiv/factors/imu_sample_influence.h"

namespace imgiv::estimator {

void appendImuIntervalRows(const factors::ImuFactor& f, int row0, std::vector<integrity::FaultDirection>& basis) {
  for (int d = 0; d < 9; ++d) {
    Eigen::VectorXd u = Eigen::VectorXd::Unit(15, d);
    f.noiseModel().whitenInPlace(u);
    integrity::FaultDirection s;
    s.values = u;
    for (int r = 0; r < 15; ++r) s.rows.push_back(row0 + r);
    basis.push_back(std::move(s));
  }
}

integrity::SubspaceUnion imuSampleStepUnion(const factors::ImuFactor& f, int row0,
                                            std::vector<integrity::FaultDirection> later_axis_steps) {
  if (!later_axis_steps.empty() && later_axis_steps.size() != 6)
    throw std::logic_error("imuSampleStepUnion: the later intervals' steps are six axes");
  integrity::SubspaceUnion out;
  appendImuIntervalRows(f, row0, out.basis);
  const bool later = !later_axis_steps.empty();
  for (integrity::FaultDirection& d : later_axis_steps) out.basis.push_back(std::move(d));
  const std::vector<factors::SampleInfluence> S = factors::sampleInfluences(f.preintegration());
  if (S.empty()) return out;
  // Member m − 1 starts at sample m (time order), its tail sum Σ_{k ≥ m} S_k built from the end.
  out.members.assign(S.size() - 1, Eigen::MatrixXd::Zero(later ? 15 : 9, 6));
  factors::SampleInfluence tail = factors::SampleInfluence::Zero();
  for (std::size_t m = S.size(); m-- > 1;) {
    tail += S[m];
    Eigen::MatrixXd& M = out.members[m - 1];
    M.topRows<9>() = -tail;
    if (later) M.bottomRows<6>().setIdentity();
  }
  return out;
}

}  // namespace imgiv::estimator
