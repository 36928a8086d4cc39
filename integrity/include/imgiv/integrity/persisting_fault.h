#pragma once
// The G mode's fault of a satellite that started at a keyframe of the smoother's window and
// persists (docs/integrity.md, "Fault hypotheses"). The test reads the satellite's rows of the
// test window only; on its older rows the fault is the continuation of what it is on the tested
// rows: per kind (pseudorange, Doppler) the least-squares line b + r t through the fault at the
// kind's tested times, carried back to the start and zero before it. A step or a ramp of the
// satellite that began at the start keyframe lies on that line, so it is in the subspace, with
// any further change on the tested rows. Per start a the subspace has one direction per tested
// row j: its unit vector, and on each older row i of its kind at t_i ≥ a the line's weight of j,
// whitened (a fault of σ_j on row j):
//   u_i = σ_j w_j(t_i) / σ_i,   w_j(t) = 1/n + (t − t̄)(t_j − t̄) / Σ_k (t_k − t̄)²
// (n tested times of the kind, mean t̄; one tested time: the constant). The starts are the times
// of the older rows; the union's basis is the unit vector of every row of the satellite (tested
// and older), so one chunk of solves gives every start's Gram (memberSubspaceSlopes). A fault
// that starts inside the test window is the default group's (any vector on the tested rows).
#include <vector>

#include "imgiv/core/row_info.h"
#include "imgiv/integrity/fault_subspace.h"

namespace imgiv::integrity {

/// One measurement row of the satellite: its row, its time, its kind ('p' pseudorange, 'd'
/// Doppler), whether the test reads it.
struct SatelliteRow {
  int row = -1;
  double t_s = 0.0;
  char kind = 'p';
  bool tested = false;
};

struct PersistingFault {
  SubspaceUnion subspaces;        // basis: the unit vectors of `rows`' rows, in their order
  std::vector<double> start_t_s;  // per member, its start (ascending)
};

/// The union over the starts for one satellite's rows (info: the system's RowInfo, for σ). No
/// member when it has no older row or no tested row.
PersistingFault persistingSatelliteFault(const std::vector<RowInfo>& info, const std::vector<SatelliteRow>& rows);

}  // namespace imgiv::integrity
