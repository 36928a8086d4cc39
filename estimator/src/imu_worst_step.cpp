#include "imu_worst_step.h"

namespace imgiv::estimator {

namespace {

ImuWorstStep toStep(const integrity::WorstFault& w, const std::vector<std::uint64_t>& starts, std::uint64_t k) {
  ImuWorstStep out;
  if (w.subspace < 0 || static_cast<std::size_t>(w.subspace) >= starts.size() || w.coefficients.size() != 6) return out;
  out.valid = true;
  for (int a = 0; a < 6; ++a) out.vector[static_cast<std::size_t>(a)] = w.coefficients[a];
  out.keyframes_back = static_cast<int>(k - starts[static_cast<std::size_t>(w.subspace)]);
  out.axis = w.axis == 0 ? 'E' : 'N';
  out.slope = w.slope;
  return out;
}

}  // namespace

void reportImuWorstSteps(const IntegrityRound& round, const integrity::EpochIntegrity& ei, std::uint64_t k,
                         IntegrityReport& rep) {
  const auto& starts = round.rows().imu_step_starts;
  for (std::size_t i = 0; i < ei.tests.size() && i < ei.worst_faults.size(); ++i) {
    if (ei.tests[i].block != SensorBlock::kImu) continue;
    rep.imu_worst = toStep(ei.worst_faults[i], starts, k);
    // The subspaces are in keyframe order: the first starts at the test window's oldest keyframe.
    if (i < ei.subspace_worst_faults.size() && !ei.subspace_worst_faults[i].empty())
      rep.imu_worst_window = toStep(ei.subspace_worst_faults[i].front(), starts, k);
  }
}

}  // namespace imgiv::estimator
