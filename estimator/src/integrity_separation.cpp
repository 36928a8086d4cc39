#include "integrity_separation.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "imgiv/integrity/separation_exclusion.h"

namespace imgiv::estimator {
namespace {

bool isMeasurement(const RowInfo& info) { return info.role == RowRole::kMeasurement; }

// The measurement rows of each satellite over the whole window, by RowInfo::id.
std::map<std::int64_t, std::vector<int>> satelliteRows(const integrity::FusedAnalysis& fa) {
  std::map<std::int64_t, std::vector<int>> by_id;
  for (int r : fa.rowsOf(SensorBlock::kGnss, [](int, const RowInfo& i) { return isMeasurement(i) && i.id >= 0; }))
    by_id[fa.system().rowInfo()[static_cast<std::size_t>(r)].id].push_back(r);
  return by_id;
}

std::vector<int> joined(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The measurement rows of the test window's IMU factors.
std::vector<int> imuTestRows(const IntegrityRound& round) {
  const integrity::FusedAnalysis& fa = round.analysis();
  const auto imu_it = round.rows().test_rows.find(SensorBlock::kImu);
  std::vector<int> imu;
  if (imu_it != round.rows().test_rows.end())
    for (int r : imu_it->second)
      if (isMeasurement(fa.system().rowInfo()[static_cast<std::size_t>(r)])) imu.push_back(r);
  return imu;
}

// The pair mode GG: each pair of the window's satellites with an equal share of its prior over
// the allocation's C(N_sat, 2) pairs, and its budget beside the single modes'.
void addPairModes(const integrity::RiskAllocation& allocation, const std::vector<integrity::SubSolution>& pairs,
                  std::vector<integrity::SeparationMode>& modes, integrity::SeparationRisk& risk) {
  risk.p_hmi_h += allocation.pairs.p_hmi_h;
  risk.p_hmi_v += allocation.pairs.p_hmi_v;
  const double each = allocation.pairs.prior / static_cast<double>(std::max(1L, allocation.pair_count));
  for (const integrity::SubSolution& sub : pairs) modes.push_back({each, sub});
}

}  // namespace

SeparationRound solutionSeparation(const IntegrityRound& round, const IntegrityOptions& options) {
  const integrity::FusedAnalysis& fa = round.analysis();
  const integrity::RiskAllocation& allocation = round.allocation();
  const auto satellites = satelliteRows(fa);
  const std::vector<int> imu = imuTestRows(round);
  const std::vector<int> vision = fa.rowsOf(SensorBlock::kVision, [](int, const RowInfo& i) { return isMeasurement(i); });
  SeparationRound out;
  std::vector<integrity::SeparationMode> modes;
  integrity::SeparationRisk risk{0.0, 0.0, options.p_fa, options.p_fa};
  const int n_sat = std::max(1, allocation.num_satellites);
  std::vector<std::vector<int>> each_satellite;
  for (const auto& [id, sat_rows] : satellites) each_satellite.push_back(sat_rows);
  for (const integrity::ModeAllocation& m : allocation.allocated()) {
    risk.p_hmi_h += m.p_hmi_h;
    risk.p_hmi_v += m.p_hmi_v;
    if (m.mode.faulty == 0) continue;
    std::vector<int> rows;  // what the mode removes besides a satellite
    if (m.mode.imu()) rows = joined(rows, imu);
    if (m.mode.vision()) rows = joined(rows, vision);
    if (!m.mode.gnss()) {
      modes.push_back({m.prior, integrity::subSolution(fa, rows)});
      const bool single = m.mode.imu() != m.mode.vision();
      if (single && m.mode.imu()) out.candidates.push_back({{imu, "imu:test window"}, SensorBlock::kImu, modes.back().sub});
      if (single && m.mode.vision()) out.candidates.push_back({{vision, "vision:all rows"}, SensorBlock::kVision, modes.back().sub});
      continue;
    }
    // One satellite at a time on top of the mode's other rows: one factorization for them all.
    // Without other rows, the satellite pairs come from the same solves when they are monitored.
    std::vector<integrity::SubSolution> subs;
    if (rows.empty()) {
      const bool with_pairs = m.mode.faulty == integrity::FaultMode::kGnss && allocation.pairs.allocated;
      integrity::GroupSubSolutions groups = integrity::groupSubSolutions(fa, each_satellite, with_pairs);
      if (with_pairs) addPairModes(allocation, groups.pairs, modes, risk);
      subs = std::move(groups.single);
    } else {
      subs = integrity::subSolutions(fa, rows, each_satellite);
    }
    auto sat = satellites.begin();
    for (std::size_t j = 0; j < subs.size(); ++j, ++sat) {
      modes.push_back({m.prior / n_sat, subs[j]});
      if (rows.empty())
        out.candidates.push_back({{sat->second, "gnss:" + satelliteName(sat->first)}, SensorBlock::kGnss, subs[j]});
    }
  }
  out.levels = integrity::separationProtectionLevels(fa.positionSigma(), modes, risk, options.hal_m, options.val_m);
  return out;
}

const SeparationCandidate* separationExclusion(const SeparationRound& ss, const IntegrityOptions& options) {
  std::vector<integrity::SubSolution> subs;
  for (const SeparationCandidate& c : ss.candidates) subs.push_back(c.sub);
  const int k = integrity::consistentCandidate(subs, options.p_fa);
  return k < 0 ? nullptr : &ss.candidates[static_cast<std::size_t>(k)];
}

}  // namespace imgiv::estimator
