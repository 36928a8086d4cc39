#pragma once
// One round of the integrity step at a keyframe (integrity_options.h), on a solved window:
// the rows of the test window by sensor block, the block specifications and the risk
// allocation, the fused (30)–(42) or the paper's (23)–(29) evaluation, and, when a test fails,
// which rows to exclude. It sees the window through its linear system, its factors and the
// keyframe each factor belongs to; the loop of rounds (exclude, re-solve, evaluate again) is
// the Estimator's (estimator_integrity.cpp).
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/marginals.h"
#include "imgiv/estimator/imu_sample_steps.h"
#include "imgiv/estimator/epoch_result.h"
#include "imgiv/estimator/integrity_options.h"
#include "imgiv/estimator/window_graph.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/persisting_fault.h"
#include "imgiv/integrity/risk_allocation.h"

namespace imgiv::estimator {

/// Rows of the system per sensor block whose factor belongs to a keyframe of the test window.
struct WindowRows {
  std::map<SensorBlock, std::vector<int>> test_rows;
  std::map<std::int64_t, std::vector<int>> satellite_pr_rows;  // pseudorange rows per satellite
  // Every measurement row (pseudorange, Doppler) of each satellite measured in the test window,
  // in the test window (with satellite_fault_over_window, in the smoother's window, older rows
  // first): the G mode's fault is any vector on them (docs/integrity.md, "Fault hypotheses").
  std::map<std::int64_t, std::vector<int>> satellite_fault_rows;
  // With satellite_fault_persisting, per satellite with rows older than the test window: the
  // faults that started at one of its older keyframes and persist (integrity/persisting_fault.h).
  std::vector<std::pair<std::int64_t, integrity::PersistingFault>> satellite_persisting;
  std::set<std::int64_t> satellites;
  std::vector<int> newest_vision_rows, newest_imu_rows;
  std::vector<int> newest_pr_rows;      // pseudorange rows of the newest keyframe
  std::vector<double> newest_pr_scale;  // σ_w / σ_total of each (paper variant: no error states)
  std::set<int> newest_systems;         // their receiver clocks (0 G, 1 R, 2 E, 3 C)
  // IMU sensor steps over the test window: accelerometer x, y, z, all; gyroscope x, y, z, all.
  std::vector<integrity::FaultDirection> imu_steps = std::vector<integrity::FaultDirection>(8);
  // The IMU step subspaces: per keyframe s of the test window, the accelerometer x, y, z and
  // gyroscope x, y, z steps over the intervals from s on (a step of any axes and of both sensors
  // at once is a combination of the six; one starting inside the window, one of those from a later s).
  // After those (from index imu_inside_start_from on), with ImuStepStarts::kIntervalIncrements
  // per interval of the test window a fault that starts inside it: any vector on its Δα, Δβ, ΔR
  // rows and the six steps over the later intervals (15 directions; 9 for the newest interval;
  // with imu_fault_ramps also the six ramps from the next keyframe over them); with
  // imu_fault_ramps and kKeyframes, per keyframe the six axis steps and six axis ramps from it
  // on (12 directions).
  std::vector<std::vector<integrity::FaultDirection>> imu_step_subspaces;
  std::vector<std::uint64_t> imu_step_starts;  // the keyframe each subspace starts at
  std::size_t imu_inside_start_from = 0;
  // With ImuStepStarts::kSamples, per interval of the test window, the steps (with
  // imu_fault_ramps, the steps and ramps) from each IMU sample inside it on (imu_sample_steps.h).
  std::vector<integrity::SubspaceUnion> imu_sample_step_unions;
  // The vision hypotheses (docs/integrity.md, "Fault hypotheses"): the test rows of each feature
  // and of each keyframe (any vector on them), and per keyframe a common offset of all its
  // observations (a 2-vector added to each: the x rows and the y rows, whitened).
  std::map<std::int64_t, std::vector<int>> vision_feature_rows;
  std::map<std::uint64_t, std::vector<int>> vision_frame_rows;
  std::map<std::uint64_t, std::vector<integrity::FaultDirection>> vision_frame_offsets;
  // Per GNSS and vision measurement row of the test window (and the older rows of
  // satellite_fault_rows): its keyframe and what it measures
  // ('p' pseudorange, 'd' Doppler; vision 'x', 'y'), for the worst faults' profiles
  // (IntegrityReport::gnss_worst, vision_worst).
  std::map<int, std::uint64_t> row_keyframe;
  std::map<int, char> row_kind;
};

/// The camera offset fault's basis: every keyframe's common offset (its x and y directions) of
/// the test window, in keyframe order. Any combination is a 2-vector added to all observations
/// of each frame, frame by frame (a timing or calibration fault of the camera over the window).
std::vector<integrity::FaultDirection> cameraOffsetBasis(const WindowRows& wr);

/// An IMU interval of the test window: its factor, first row and sample influences.
struct ImuInterval {
  const factors::ImuFactor* factor = nullptr;
  int row0 = 0;
  ImuIntervalInfluence influence;
};
using ImuStepsByKeyframe = std::map<std::uint64_t, std::vector<integrity::FaultDirection>>;

/// What an exclusion takes out: the rows (empty: no redundancy left to locate the fault) and
/// its name in IntegrityReport::excluded ("gnss:G05", "imu:interval 12", "vision:frame 40", …).
struct ExclusionChoice {
  std::vector<int> rows;
  std::string what;
};

class IntegrityRound {
 public:
  /// marginals: of the window's system at its solution (both must outlive the round); k: the
  /// newest keyframe; G: the 3 × n map from the system's columns to its ENU position.
  /// keyframe_t: each keyframe's time (the persisting satellite faults' lines).
  IntegrityRound(const Marginals& marginals, const FactorGraph& graph, const FactorKeyframes& keyframe_of,
                 std::uint64_t k, const Eigen::MatrixXd& G, const IntegrityOptions& options,
                 const std::map<std::uint64_t, double>& keyframe_t);

  /// The tests and the PEB of every mode; kPaper throws when the paper's per-sensor solutions
  /// cannot be formed (too few rows of a sensor for its states).
  integrity::EpochIntegrity evaluate(PebVariant variant) const;
  /// The rows to exclude for the failed test `worst`: for vision the newest frame when most of
  /// its rows are beyond the w-test threshold, else those rows; otherwise the largest normalized
  /// residual's satellite (all its GNSS rows of the test window), IMU interval or feature.
  ExclusionChoice chooseExclusion(const integrity::BlockTest& worst) const;
  /// G H⁻¹(−g): how far the newest position is from the linearized optimum x̂ = x − H⁻¹ g at
  /// which the tests and bounds hold.
  Eigen::Vector3d pendingStep() const;

  const WindowRows& rows() const { return rows_; }
  /// The fused quantities of the round's solution (P, K, residuals) over its system.
  const integrity::FusedAnalysis& analysis() const { return analysis_; }
  /// The risk allocation of the round (IntegrityOptions::perEpochRisk(), N_sat of the test window).
  const integrity::RiskAllocation& allocation() const { return allocation_; }

 private:
  struct OlderGnssRows {
    // Satellites with a measurement (not excluded) in the test window. The error-state process
    // rows of a satellite without one (all its rows excluded) are left out of the GNSS test and
    // its fault candidates: the states are then seen only through the excluded factors, so such
    // a row has no redundancy (d_u = 0) and a position effect at the excluded factors' 1e-8
    // weight, a slope 0/0 that made the G mode's PEB infinite after every satellite exclusion.
    std::set<std::int64_t> measured;
    // A satellite's pseudoranges older than the test window: its constant bias covers all its
    // rows in the smoother's window (docs/integrity.md, "Fault hypotheses").
    std::map<std::int64_t, std::vector<int>> pr_rows;
    // With satellite_fault_over_window or satellite_fault_persisting, its pseudorange and
    // Doppler rows older than the test window: over the window they join its group (rows of no
    // keyframe, the marginalization prior's, cannot); persisting, they carry its faults back.
    std::map<std::int64_t, std::vector<int>> measurement_rows;
  };
  OlderGnssRows olderGnssRows(const FactorGraph& graph, const FactorKeyframes& keyframe_of, std::uint64_t k_min,
                              WindowRows& wr) const;
  WindowRows collectRows(const FactorGraph& graph, const FactorKeyframes& keyframe_of,
                         const std::map<std::uint64_t, double>& keyframe_t) const;
  void addPersistingFaults(const OlderGnssRows& older, const std::map<std::uint64_t, double>& keyframe_t,
                           WindowRows& wr) const;
  void addVisionRows(const Factor& f, int r0, std::uint64_t keyframe, WindowRows& wr) const;
  void addImuStepSubspaces(const ImuStepsByKeyframe& by_keyframe, const std::map<std::uint64_t, ImuInterval>& intervals,
                           WindowRows& wr) const;
  std::vector<integrity::BlockSpec> blockSpecs() const;
  void addVisionHypotheses(integrity::BlockSpec& spec) const;
  integrity::RiskAllocation riskAllocation() const;
  integrity::EpochIntegrity evaluatePaper() const;

  const Marginals& marginals_;
  const SparseLinearSystem& system_;
  const IntegrityOptions& options_;
  std::uint64_t k_;
  Eigen::MatrixXd G_;
  WindowRows rows_;
  integrity::FusedAnalysis analysis_;
  std::vector<integrity::BlockSpec> specs_;
  integrity::RiskAllocation allocation_;
};

/// "G05" for a satellite's RowInfo::id (the number itself when it names none).
std::string satelliteName(std::int64_t id);

/// The largest test ratio statistic / threshold among the failed tests; nullptr when none failed.
const integrity::BlockTest* worstFailedTest(const std::vector<integrity::BlockTest>& tests);

}  // namespace imgiv::estimator
