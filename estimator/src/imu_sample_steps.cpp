#include "imgiv/estimator/imu_sample_steps.h"

#include <stdexcept>

namespace imgiv::estimator {

ImuIntervalInfluence imuIntervalInfluence(const factors::ImuFactor& f) {
  ImuIntervalInfluence out;
  const std::vector<factors::ImuSample>& samples = f.preintegration().samples();
  out.samples = factors::sampleInfluences(f.preintegration());
  if (out.samples.empty()) return out;
  out.t_start = samples.front().t_s;
  out.t_end = samples.back().t_s;
  for (std::size_t k = 0; k < out.samples.size(); ++k) {
    out.step += out.samples[k];
    out.ramp += (samples[k].t_s - out.t_start) * out.samples[k];
  }
  return out;
}

void appendWhitenedImuRows(const factors::ImuFactor& f, int row0, Eigen::VectorXd u, integrity::FaultDirection& d) {
  if (u.size() != 15) throw std::logic_error("appendWhitenedImuRows: an IMU factor has 15 rows");
  f.noiseModel().whitenInPlace(u);
  const Eigen::Index n0 = d.values.size();
  d.values.conservativeResize(n0 + 15);
  d.values.tail(15) = u;
  for (int r = 0; r < 15; ++r) d.rows.push_back(row0 + r);
}

void appendImuIntervalRows(const factors::ImuFactor& f, int row0, std::vector<integrity::FaultDirection>& basis) {
  for (int d = 0; d < 9; ++d) {
    integrity::FaultDirection s;
    appendWhitenedImuRows(f, row0, Eigen::VectorXd::Unit(15, d), s);
    basis.push_back(std::move(s));
  }
}

void appendImuRampAxes(const factors::ImuFactor& f, int row0, const ImuIntervalInfluence& influence, double t_origin,
                       std::vector<integrity::FaultDirection>& ramps) {
  if (ramps.size() != 6) throw std::logic_error("appendImuRampAxes: the ramps are six axes");
  const factors::SampleInfluence moved = -(influence.ramp + (influence.t_start - t_origin) * influence.step);
  for (int a = 0; a < 6; ++a) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(15);
    u.head<9>() = moved.col(a);
    appendWhitenedImuRows(f, row0, std::move(u), ramps[static_cast<std::size_t>(a)]);
  }
}

integrity::SubspaceUnion imuSampleFaultUnion(const factors::ImuFactor& f, int row0,
                                             const ImuIntervalInfluence& influence, bool ramps,
                                             std::vector<integrity::FaultDirection> later_axis_steps,
                                             std::vector<integrity::FaultDirection> later_axis_ramps) {
  const bool later = !later_axis_steps.empty();
  if (later && later_axis_steps.size() != 6)
    throw std::logic_error("imuSampleFaultUnion: the later intervals' steps are six axes");
  if (later && ramps && later_axis_ramps.size() != 6)
    throw std::logic_error("imuSampleFaultUnion: the later intervals' ramps are six axes");
  if ((!later || !ramps) && !later_axis_ramps.empty())
    throw std::logic_error("imuSampleFaultUnion: later ramps without later steps or without ramps");
  integrity::SubspaceUnion out;
  appendImuIntervalRows(f, row0, out.basis);
  for (integrity::FaultDirection& d : later_axis_steps) out.basis.push_back(std::move(d));
  for (integrity::FaultDirection& d : later_axis_ramps) out.basis.push_back(std::move(d));
  const std::vector<factors::SampleInfluence>& S = influence.samples;
  if (S.empty()) return out;
  const std::vector<factors::ImuSample>& samples = f.preintegration().samples();
  const Eigen::Index rows = static_cast<Eigen::Index>(out.basis.size());
  // Member of start sample m (time order), its tail sums Σ_{k ≥ m} S_k and Σ_{k ≥ m} t'_k S_k
  // (t' = t − t_start, against round-off at large t) built from the end.
  const std::size_t first = ramps ? 0 : 1;
  out.members.assign(S.size() - first, Eigen::MatrixXd::Zero(rows, ramps ? 12 : 6));
  factors::SampleInfluence tail = factors::SampleInfluence::Zero(), tail_t = factors::SampleInfluence::Zero();
  for (std::size_t m = S.size(); m-- > first;) {
    const double tm = samples[m].t_s - influence.t_start;
    tail += S[m];
    tail_t += tm * S[m];
    Eigen::MatrixXd& M = out.members[m - first];
    M.block<9, 6>(0, 0) = -tail;
    if (later) M.block<6, 6>(9, 0).setIdentity();
    if (!ramps) continue;
    M.block<9, 6>(0, 6) = -(tail_t - tm * tail);  // −Σ_{k ≥ m} (t_k − t_m) S_k
    if (!later) continue;
    M.block<6, 6>(9, 6) = (influence.t_end - samples[m].t_s) * Eigen::Matrix<double, 6, 6>::Identity();
    M.block<6, 6>(15, 6).setIdentity();
  }
  return out;
}

}  // namespace imgiv::estimator
