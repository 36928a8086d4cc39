#include "imu_worst_step.h"

#include <algorithm>
#include <cstddef>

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
  const std::size_t keyframe_starts = round.rows().imu_inside_start_from;
  for (std::size_t i = 0; i < ei.tests.size() && i < ei.subspace_worst_faults.size(); ++i) {
    if (ei.tests[i].block != SensorBlock::kImu) continue;
    const std::vector<integrity::WorstFault>& each = ei.subspace_worst_faults[i];
    // The steps from a keyframe (the first keyframe_starts subspaces, in keyframe order: the
    // first from the test window's oldest): a physical step of the six axes. The subspaces of a
    // step starting inside an interval after them hold free interval rows, not a step vector.
    const std::size_t n = std::min(keyframe_starts, each.size());
    if (n == 0) continue;
    const auto worst = std::max_element(each.begin(), each.begin() + static_cast<std::ptrdiff_t>(n),
                                        [](const integrity::WorstFault& a, const integrity::WorstFault& b) {
                                          return a.slope < b.slope;
                                        });
    rep.imu_worst = toStep(*worst, starts, k);
    rep.imu_worst_window = toStep(each.front(), starts, k);
  }
}

}  // namespace imgiv::estimator
