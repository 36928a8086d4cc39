#pragma once
// One epoch of the monitor in one call: the block tests (eqs. 7–13), each faulty sensor's
// max slope, its λ_a at each allocated mode's P_MD (ModeAllocation::p_md_h, p_md_v), and the
// PEB of every allocated mode (eqs. 30–42), in the fused variant
// (default) or the paper variant (eqs. 23–29) with the same detector.
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "imgiv/integrity/all_rows_subspace.h"
#include "imgiv/integrity/fault_detection.h"
#include "imgiv/integrity/fault_subspace.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/paper_mode.h"
#include "imgiv/integrity/protection_level.h"
#include "imgiv/integrity/risk_allocation.h"
#include "imgiv/integrity/row_group_subspace.h"

namespace imgiv::integrity {

/// What the caller decides for one sensor block.
struct BlockSpec {
  SensorBlock block = SensorBlock::kOther;
  /// Rows of the statistic (the window, or the rows of the last M epochs).
  std::vector<int> test_rows;
  /// Single-row fault candidates; empty means test_rows. Rows outside test_rows are not seen by
  /// this statistic (slope ∞ unless they do not move the position): rows of older epochs are
  /// meant to have been screened when they were in the test window.
  std::vector<int> fault_rows;
  /// Multi-row faults (a satellite over the window, a bias step) besides the single rows.
  std::vector<FaultDirection> extra_faults;
  double p_fa = 1e-5;
  /// Upper limit of the P_MD this block's λ_a is computed at: a mode uses min(its own P_MD, this).
  double p_md = 1.0;
  /// false: the block's fault model is extra_faults only (e.g. an IMU fault is a sensor step,
  /// which moves all rows of an interval together; a fault of one pre-integration row alone,
  /// a bias random-walk row say, is not a physical IMU fault).
  bool single_row_faults = true;
  /// The extra_faults may also be detected by the other blocks' statistics: a fault u of this
  /// block puts d_u,t into test t too, and in a mode that holds block t fault-free the alarm is
  /// missed only if every test misses it, P(all miss) ≤ P(test t misses) ≤ P_MD once
  /// β² d_u,t ≥ λ_a,t. So the term of u there is |K u|_q min_t √(λ_a,t / d_u,t) over its own
  /// test and those (what keeps an IMU step bounded when the IMU block alone has no redundancy).
  bool other_tests_detect = false;
  /// Fault subspaces (fault_subspace.h): a fault may be any combination of each one's basis; its
  /// worst direction's slope against this block's test (subspaceSlope) enters the max slope.
  std::vector<std::vector<FaultDirection>> fault_subspaces{};
  /// Unions of fault subspaces of one basis each (fault_subspace.h, SubspaceUnion: a satellite
  /// fault that started at any keyframe of the window and persists, persisting_fault.h): the
  /// fault may lie in any member of a union; each member's worst direction enters the max slope.
  std::vector<SubspaceUnion> subspace_unions{};
  /// The fault may be any vector on test_rows (all_rows_subspace.h: the paper's vision fault
  /// moves every feature). It contains every single test row, feature and frame, so the single
  /// rows of test_rows are not searched; those of fault_rows outside it still are.
  bool all_rows_fault = false;
  /// Row groups (row_group_subspace.h): the fault may be any vector on the rows of one group (a
  /// vision feature's rows, a frame's), each a subset of test_rows. A group contains its single
  /// rows, so only the single-row candidates in no group are searched one by one.
  std::vector<std::vector<int>> row_groups{};
  /// One fault per satellite (its bias over the test window). When the allocation monitors the
  /// pairs (RiskAllocation::pairs), every two of them at once (worstPairSlope) give the GNSS
  /// term's pair_slope, the bound of the pair mode "GG".
  std::vector<FaultDirection> satellite_faults{};
};

/// A block's worst fault direction among its fault subspaces (BlockSpec::fault_subspaces), for
/// a user who tests the bound along it (imgiv sweep --direction worst): the subspace and the
/// horizontal axis (E or N) of the largest slope, and the coefficients c of u = U c there (the
/// argmax of |(K u)_q|² / d_u, SubspaceSlope::argmax), scaled to ‖c‖ = 1; the ratio is
/// scale-free, so c attains the slope. subspace −1: no subspace, or none with a finite slope > 0.
struct WorstFault {
  int subspace = -1;   // of the fault subspaces, or of the subspace unions (EpochIntegrity::worst_union_faults)
  int axis = -1;       // 0 E, 1 N
  double slope = 0.0;  // the horizontal slope there
  Eigen::VectorXd coefficients;  // in a union: over its basis (M_a c), norm 1
};

struct EpochIntegrity {
  std::vector<BlockTest> tests;         // one per spec, in order
  /// One per spec, in order, at the smallest P_MD of a mode with a faulty sensor (the largest λ_a).
  std::vector<SensorFaultTerm> terms;
  /// The terms at every P_MD the allocated modes use, by P_MD (ascending).
  std::vector<std::pair<double, std::vector<SensorFaultTerm>>> terms_at_p_md;
  /// One per spec, in order (the fused variant; the paper variant leaves them empty).
  std::vector<WorstFault> worst_faults;
  /// Per spec, each of its fault subspaces' own worst horizontal direction (subspace = its index).
  std::vector<std::vector<WorstFault>> subspace_worst_faults;
  /// One per spec, in order: the worst fault among its row groups (BlockSpec::row_groups; group
  /// −1 where it has none, or the paper variant).
  std::vector<WorstGroupFault> worst_groups;
  /// One per spec, in order: the worst horizontal direction among its subspace unions' members
  /// (BlockSpec::subspace_unions; subspace −1 where it has none).
  std::vector<WorstFault> worst_union_faults;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // fused P or the paper's eq. (29)
  ProtectionLevels levels;
  bool anyFailed() const;
};

EpochIntegrity evaluateFused(const FusedAnalysis& analysis, const std::vector<BlockSpec>& blocks,
                             const RiskAllocation& allocation, double hal,
                             double val = std::numeric_limits<double>::infinity());

/// The paper variant: the same tests and λ_a (from analysis), the covariance and slopes of
/// paper (one PaperSensorResult per block of blocks, matched by SensorBlock).
EpochIntegrity evaluatePaper(const FusedAnalysis& analysis, const PaperModeResult& paper,
                             const std::vector<BlockSpec>& blocks, const RiskAllocation& allocation, double hal,
                             double val = std::numeric_limits<double>::infinity());

}  // namespace imgiv::integrity
