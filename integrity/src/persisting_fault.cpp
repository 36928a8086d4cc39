#include "imgiv/integrity/persisting_fault.h"

#include <algorithm>
#include <map>
#include <set>

namespace imgiv::integrity {

namespace {

// The least-squares line through the values at `times` evaluated at t, as weights on those
// values: w_j(t) = 1/n + (t − t̄)(t_j − t̄) / Σ_k (t_k − t̄)² (one distinct time: 1/n each).
std::vector<double> lineWeights(const std::vector<double>& times, double t) {
  const double n = static_cast<double>(times.size());
  double mean = 0.0, spread = 0.0;
  for (double tj : times) mean += tj / n;
  for (double tj : times) spread += (tj - mean) * (tj - mean);
  std::vector<double> w;
  for (double tj : times) w.push_back(1.0 / n + (spread > 0.0 ? (t - mean) * (tj - mean) / spread : 0.0));
  return w;
}

}  // namespace

PersistingFault persistingSatelliteFault(const std::vector<RowInfo>& info, const std::vector<SatelliteRow>& rows) {
  PersistingFault out;
  std::map<char, std::vector<std::size_t>> tested_of_kind;  // indices into rows
  std::vector<std::size_t> tested;
  std::set<double> starts;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].tested) {
      tested.push_back(i);
      tested_of_kind[rows[i].kind].push_back(i);
    } else {
      starts.insert(rows[i].t_s);
    }
  }
  if (tested.empty() || starts.empty()) return out;
  for (const SatelliteRow& r : rows) out.subspaces.basis.push_back(unitRowFault(r.row));
  std::map<std::size_t, Eigen::Index> column;  // of each tested row in a member
  for (std::size_t c = 0; c < tested.size(); ++c) column[tested[c]] = static_cast<Eigen::Index>(c);
  auto sigma = [&](std::size_t i) { return info[static_cast<std::size_t>(rows[i].row)].sigma; };
  for (double a : starts) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(tested.size()));
    for (std::size_t j : tested) M(static_cast<Eigen::Index>(j), column[j]) = 1.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto kind = tested_of_kind.find(rows[i].kind);
      if (rows[i].tested || rows[i].t_s < a || kind == tested_of_kind.end()) continue;
      std::vector<double> times;
      for (std::size_t j : kind->second) times.push_back(rows[j].t_s);
      const std::vector<double> w = lineWeights(times, rows[i].t_s);
      // A fault of σ_j on tested row j (whitened 1) is σ_j w_j(t_i) on row i, whitened by σ_i.
      for (std::size_t k = 0; k < w.size(); ++k) {
        const std::size_t j = kind->second[k];
        M(static_cast<Eigen::Index>(i), column[j]) = sigma(j) * w[k] / sigma(i);
      }
    }
    out.subspaces.members.push_back(std::move(M));
    out.start_t_s.push_back(a);
  }
  return out;
}

}  // namespace imgiv::integrity
