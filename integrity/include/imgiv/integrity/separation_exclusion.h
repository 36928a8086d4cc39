#pragma once
// Exclusion by solution separation (ARAIM ADD v4.2, the exclusion function; Blanch, Walter and
// Enge 2014, "Exclusion for Advanced RAIM"): when a separation test alarms, the fault is the
// mode whose sub-solution is consistent — here, whose own χ² over the rows it keeps
// (SubSolution::chi_square, dof) is below χ²⁻¹(1 − P_FA; dof). The ADD accepts a candidate
// when the tests of that subset pass, its χ² and the separations of its own sub-solutions;
// only the χ² is applied here (the sub-sub-solutions of every pair of modes are not formed).
// Of several consistent candidates, the one of smallest χ² / threshold: the most likely (the
// largest e_Fᵀ S̃_FF⁺ e_F taken out of the window's RSS, the generalized likelihood ratio of
// the mode, at similar dof).
#include <vector>

#include "imgiv/integrity/solution_separation.h"

namespace imgiv::integrity {

struct CandidateTest {
  double statistic = 0.0;  // SubSolution::chi_square
  double threshold = 0.0;  // χ²⁻¹(1 − P_FA; dof), +∞ for dof ≤ 0
  int dof = 0;
  bool consistent = false;  // position observable and statistic ≤ threshold (dof > 0)
};

CandidateTest candidateTest(const SubSolution& sub, double p_fa);

/// The index of the candidate to exclude (the consistent one of smallest statistic / threshold),
/// −1 when none is consistent.
int consistentCandidate(const std::vector<SubSolution>& candidates, double p_fa);

}  // namespace imgiv::integrity
