#pragma once
// Solution separation on a round's window (IntegrityOptions::solution_separation;
// integrity/separation_protection_level.h): one sub-solution per monitored fault mode of the
// round's risk allocation, with that mode's measurement rows removed —
//   G: one satellite, all its pseudorange and Doppler rows in the window (one sub-mode per
//      satellite, each with the mode's prior over the satellites of the test window);
//   I: the IMU rows of the test window;  V: every vision row of the window;
//   GI, GV, IV, GIV: the unions —
// and ARAIM's thresholds and HPL/VPL from them, with the allocation's horizontal and vertical
// budgets (the same as the PEB's) and P_FA of the run for each domain. When the allocation
// monitors the satellite pairs (GG: P(2+ satellites) > P_THRES), also one sub-solution per pair
// of the window's satellites, without both satellites' rows, each with an equal share of GG's
// prior over the allocation's C(N_sat, 2) pairs, and GG's budget in the level's.
// The single-sensor sub-solutions (each satellite, I, V) are also the exclusion candidates of
// IntegrityOptions::ExclusionRule::kSeparation (integrity/separation_exclusion.h).
#include <vector>

#include "imgiv/estimator/integrity_options.h"
#include "imgiv/integrity/separation_protection_level.h"
#include "integrity_round.h"

namespace imgiv::estimator {

/// A mode that exclusion by separation may take out: its rows, its name and its sub-solution.
struct SeparationCandidate {
  ExclusionChoice exclusion;
  SensorBlock block = SensorBlock::kOther;
  integrity::SubSolution sub;
};

struct SeparationRound {
  integrity::SeparationLevels levels;
  std::vector<SeparationCandidate> candidates;  // each satellite (G), I, V, as the allocation monitors them
};

SeparationRound solutionSeparation(const IntegrityRound& round, const IntegrityOptions& options);

/// The candidate to exclude after a separation alarm (integrity::consistentCandidate over the
/// round's candidates, P_FA of the run); nullptr when no candidate is consistent.
const SeparationCandidate* separationExclusion(const SeparationRound& ss, const IntegrityOptions& options);

}  // namespace imgiv::estimator
