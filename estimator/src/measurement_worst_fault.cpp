#include "measurement_worst_fault.h"

#include <cstdio>
#include <iterator>

namespace imgiv::estimator {

namespace {

std::string timeName(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", t_s);
  return buf;
}

// The key of a map's n-th entry.
template <class Map>
typename Map::key_type nthKey(const Map& m, int n) {
  return std::next(m.begin(), n)->first;
}

double timeOf(const std::map<std::uint64_t, double>& keyframe_t, std::uint64_t k) {
  const auto it = keyframe_t.find(k);
  return it == keyframe_t.end() ? 0.0 : it->second;
}

// The profile of u on its rows: each row's keyframe time, kind, id and u σ.
std::vector<WorstFaultRow> profileOf(const IntegrityRound& round, const integrity::FaultDirection& u,
                                     const std::map<std::uint64_t, double>& keyframe_t) {
  const WindowRows& wr = round.rows();
  const auto& info = round.analysis().system().rowInfo();
  std::vector<WorstFaultRow> out;
  for (std::size_t i = 0; i < u.rows.size(); ++i) {
    const int r = u.rows[i];
    WorstFaultRow row;
    const auto k = wr.row_keyframe.find(r);
    if (k != wr.row_keyframe.end()) row.t_s = timeOf(keyframe_t, k->second);
    const auto kind = wr.row_kind.find(r);
    if (kind != wr.row_kind.end()) row.kind = kind->second;
    row.id = info[static_cast<std::size_t>(r)].id;
    row.whitened = u.values[static_cast<Eigen::Index>(i)];
    row.value = row.whitened * info[static_cast<std::size_t>(r)].sigma;
    out.push_back(row);
  }
  return out;
}

MeasurementWorstFault fromGroup(const IntegrityRound& round, const integrity::WorstGroupFault& w, std::string group,
                                const std::map<std::uint64_t, double>& keyframe_t) {
  MeasurementWorstFault out;
  out.valid = true;
  out.group = std::move(group);
  out.axis = w.axis == 0 ? 'E' : 'N';
  out.slope = w.slope;
  out.rows = profileOf(round, w.fault, keyframe_t);
  return out;
}

// The V mode's worst: of the feature and frame groups, or of the camera offset, the larger.
MeasurementWorstFault visionWorst(const IntegrityRound& round, const integrity::WorstGroupFault& g,
                                  const integrity::WorstFault& offset, const std::map<std::uint64_t, double>& keyframe_t) {
  const WindowRows& wr = round.rows();
  const int features = static_cast<int>(wr.vision_feature_rows.size());
  const bool group_valid = g.group >= 0 && g.group < features + static_cast<int>(wr.vision_frame_rows.size());
  const std::vector<integrity::FaultDirection> offsets = cameraOffsetBasis(wr);
  const bool offset_valid = offset.subspace == 0 && !offsets.empty() &&
                            offset.coefficients.size() == static_cast<Eigen::Index>(offsets.size());
  if (offset_valid && (!group_valid || offset.slope > g.slope)) {
    integrity::WorstGroupFault as_group{0, offset.axis, offset.slope, integrity::combineFaults(offsets, offset.coefficients)};
    as_group.fault.values /= as_group.fault.values.norm();
    return fromGroup(round, as_group, "camera offset", keyframe_t);
  }
  if (!group_valid) return {};
  const std::string name = g.group < features
                               ? "feature " + std::to_string(nthKey(wr.vision_feature_rows, g.group))
                               : "frame " + timeName(timeOf(keyframe_t, nthKey(wr.vision_frame_rows, g.group - features)));
  return fromGroup(round, g, name, keyframe_t);
}

// The G mode's worst: of the satellites' groups (any vector on the tested rows), or of the faults
// that started at an older keyframe and persist (WindowRows::satellite_persisting), the larger.
MeasurementWorstFault gnssWorst(const IntegrityRound& round, const integrity::WorstGroupFault& g,
                                const integrity::WorstFault& persisting, const std::map<std::uint64_t, double>& keyframe_t) {
  const WindowRows& wr = round.rows();
  const bool group_valid = g.group >= 0 && g.group < static_cast<int>(wr.satellite_fault_rows.size());
  const bool persisting_valid = persisting.subspace >= 0 && persisting.subspace < static_cast<int>(wr.satellite_persisting.size());
  if (persisting_valid && (!group_valid || persisting.slope > g.slope)) {
    const auto& [sat, fault] = wr.satellite_persisting[static_cast<std::size_t>(persisting.subspace)];
    const integrity::WorstGroupFault as_group{
        0, persisting.axis, persisting.slope, integrity::combineFaults(fault.subspaces.basis, persisting.coefficients)};
    return fromGroup(round, as_group, satelliteName(sat), keyframe_t);
  }
  if (!group_valid) return {};
  return fromGroup(round, g, satelliteName(nthKey(wr.satellite_fault_rows, g.group)), keyframe_t);
}

}  // namespace

void reportMeasurementWorstFaults(const IntegrityRound& round, const integrity::EpochIntegrity& ei,
                                  const std::map<std::uint64_t, double>& keyframe_t, IntegrityReport& rep) {
  for (std::size_t i = 0; i < ei.tests.size() && i < ei.worst_groups.size() && i < ei.worst_faults.size(); ++i) {
    const integrity::WorstGroupFault& g = ei.worst_groups[i];
    if (ei.tests[i].block == SensorBlock::kGnss)
      rep.gnss_worst = gnssWorst(round, g, i < ei.worst_union_faults.size() ? ei.worst_union_faults[i] : integrity::WorstFault{},
                                 keyframe_t);
    if (ei.tests[i].block == SensorBlock::kVision)
      rep.vision_worst = visionWorst(round, g, ei.worst_faults[i], keyframe_t);
  }
}

}  // namespace imgiv::estimator
