#pragma once
// What the estimator's integrity step (paper section III; docs/architecture.md, "Integrity")
// is asked to do at each keyframe, and what it reports.
//
// At each keyframe, after the window is solved: the fused quantities of integrity/ from the
// window's factorization (P = G H⁻¹ Gᵀ, K, leverages; G maps a state increment to the ENU
// position of the newest keyframe, ψ included), one χ² test per sensor block over the rows of
// the last `window_epochs` keyframes (eqs. 7–13; GNSS by default over the whole window,
// `gnss_window_epochs`), and when a test fails and exclusion is on, the FDE loop: GNSS, the
// satellite with the largest normalized residual |e|/√r (all its pseudorange and Doppler rows in
// the test window); IMU, the pre-integration interval with the
// largest normalized residual; vision, the features of the test window whose normalized
// residual exceeds the two-sided normal quantile of P_FA (the largest one if none does), or
// the whole newest frame when most of it does. An excluded factor stays in the graph with its
// σ multiplied by `exclusion_sigma_scale` (structure and rank kept, symbolic analysis reused;
// its information is negligible) and leaves its block's test. Then re-solve and re-test, at
// most `max_exclusions` times. The PEB of every allocated mode (eqs. 30–42) is computed on
// the final solution, in the fused variant (default) or the paper's (eqs. 23–29).
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "imgiv/integrity/risk_allocation.h"

namespace imgiv::estimator {

enum class PebVariant { kFused, kPaper };

/// What detects and chooses an exclusion in the FDE loop.
enum class ExclusionRule {
  kChiSquare,   // a failed block test; its largest normalized residual's satellite, interval or feature
  kSeparation,  // a separation alarm; the mode whose sub-solution is consistent (integrity/separation_exclusion.h)
};

/// How the numbers of IntegrityOptions::risk are read.
enum class RiskUnit {
  kPerEpoch,  // as they are: probabilities per keyframe evaluation
  kPerHour,   // per hour, converted to per epoch over the independent samples of an hour
};

/// Where an IMU sensor step of the I mode may start, within the test window.
enum class ImuStepStarts {
  /// At a keyframe: the six axis steps from each keyframe on (6 directions per start).
  kKeyframes,
  /// Also at any IMU sample inside an interval: per start sample the six axes of the step from
  /// it on, through the interval's pre-integration (imgiv/estimator/imu_sample_steps.h). The
  /// exact set of the steps; on the sports field it raises the I mode's mean bound by about a
  /// fifth over kKeyframes, at about a tenth more CPU.
  kSamples,
  /// Also any change of one interval's pre-integrated Δα, Δβ, ΔR with the step continuing on
  /// the later intervals (15 directions per interval): a superset of kSamples that needs no
  /// samples, loose (about twice the I mode's bound of kKeyframes on the sports field).
  kIntervalIncrements,
};

struct IntegrityOptions {
  bool enabled = false;
  double hal_m = 6.0;                                       // horizontal alert limit
  double val_m = std::numeric_limits<double>::infinity();   // vertical (not used by default)
  /// The risk numbers, read per `risk_unit`. Default: the paper's Table I values (P_HMI 1e-7,
  /// P(G) 1e-5 per satellite, P(I) 1e-3, P(V) 1e-4: RiskConfig::paper()), which the paper gives
  /// per hour, read as per epoch (kPerEpoch).
  integrity::RiskConfig risk = integrity::RiskConfig::paper();
  RiskUnit risk_unit = RiskUnit::kPerEpoch;
  /// The correlation time of the errors: an hour holds 3600 / error_correlation_s independent
  /// samples (the exposure, as ARAIM counts it), what converts per hour to per epoch and back.
  double error_correlation_s = 1.0;
  /// kPerHour: the priors P(G), P(I), P(V) are fault rates per hour, converted too (otherwise
  /// they are per-epoch probabilities already; only P_HMI and the unallocated budget convert).
  bool convert_priors = false;
  double p_fa = 1e-5;  // per block test and epoch
  /// Upper limit of every mode's P_MD (1: each mode's P_MD is its own conditional budget
  /// P_HMI,i / P(F_i), integrity/risk_allocation.h); lower only makes the bounds larger.
  double p_md = 1.0;
  int window_epochs = 5;  // M: keyframes whose rows form each block's statistic
  /// The GNSS block's own M: the keyframes whose GNSS rows form its test and the G mode's
  /// satellite faults. 0 (the default): every keyframe of the smoother's window, so that every
  /// GNSS row in the window is both tested and inside a satellite's fault. A positive M takes the
  /// newest M only (the paper's configuration: M = window_epochs); a satellite's older rows in
  /// the window are then assumed fault-free (docs/integrity.md, "Fault hypotheses").
  int gnss_window_epochs = 0;
  int gnssWindowEpochs() const { return gnss_window_epochs > 0 ? gnss_window_epochs : std::numeric_limits<int>::max(); }
  /// A satellite's constant bias (the G mode's multi-row fault) covers all its pseudoranges in
  /// the smoother's window, not only those of the last M keyframes (docs/integrity.md, "Fault
  /// hypotheses"). Off by default: on the 300 s sports field it raises the G mode's mean HPEB
  /// 2.23 → 2.82 m (20 m while the window fills) and takes the fault-free availability 99.5 →
  /// 98.0 %; off, the older rows rely on having been tested when their keyframes were the newest M.
  bool satellite_bias_over_window = false;
  /// The G mode's fault is a single GNSS row or a satellite's constant bias (the former
  /// default) instead of any vector on one satellite's pseudorange and Doppler rows of the test
  /// window (a ramp, a step that starts inside the window, a Doppler fault with it).
  bool satellite_fault_single_rows = false;
  /// The G mode's fault is any vector on one satellite's pseudorange and Doppler rows of the
  /// whole smoother's window (its keyframes older than the test window too, and so its constant
  /// bias over the window) instead of those of the test window only (docs/integrity.md, "Fault
  /// hypotheses"). Off by default (see there for what it costs in bound and availability).
  bool satellite_fault_over_window = false;
  /// The G mode's faults also include a satellite fault that started at any keyframe of the
  /// smoother's window older than the test window and persists: any vector on the satellite's
  /// tested rows, continued on its older rows from the start on by the least-squares line
  /// through its tested pseudoranges (Dopplers) (integrity/persisting_fault.h, docs/integrity.md,
  /// "Fault hypotheses"): a step or ramp that began up to the smoother's window ago. Off by
  /// default: on the 120 s sports field (seeds 1–3) the G mode's mean HPEB goes 2.4–2.6 →
  /// 4.2–5.0 m, finite everywhere, and the availability 98.4 → 89–93 %.
  bool satellite_fault_persisting = false;
  /// Where the I mode's sensor steps may start (docs/integrity.md, "Fault hypotheses"); every
  /// step lasts to the newest keyframe, on any combination of axes of both sensors.
  ImuStepStarts imu_step_starts = ImuStepStarts::kSamples;
  /// The I mode's faults are a step and a ramp (a constant drift of the reading) of any axes
  /// of both sensors from each start, and their sums, instead of steps only (docs/integrity.md,
  /// "Fault hypotheses"; imgiv/estimator/imu_sample_steps.h). Off by default: a drift of the
  /// reading looks like the bias random walk, and on the 120 s sports field the I mode's bound
  /// doubles (median per keyframe ×2.0), the fused bound grows ×1.8 at the median keyframe and
  /// the availability at AL 6 m falls by a quarter to a third.
  bool imu_fault_ramps = false;
  /// The vision fault is any vector on the vision test rows (every feature and frame at once,
  /// integrity/all_rows_subspace.h) instead of one feature, one frame or the camera's offset
  /// (the default, vision_fault_single_rows below). Off by default: on the 300 s
  /// sports field it raises the V mode's mean HPEB 1.90 → 2.42 m, and after an IMU or vision
  /// exclusion the V bounds reach kilometres (all features moving together mimic a pose change
  /// that only the excluded rows contradicted), so the fused average HPEB of the exclusion
  /// modes goes 2.66 → 5.5–8.3 m and their availability 98.4 → 97.7 % (docs/integrity.md).
  bool vision_fault_all_rows = false;
  /// The vision fault is one row at a time (the former default) instead of any vector on one
  /// feature's rows, on one keyframe's rows, or the camera's offset (per keyframe a common
  /// offset of its observations, all keyframes of the test window at once).
  bool vision_fault_single_rows = false;
  bool exclusion = true;
  int max_exclusions = 6;
  double exclusion_sigma_scale = 1e4;
  /// An excluded IMU interval keeps its bias random-walk rows. Off by default: on the mixed
  /// fault run it stopped the biases from absorbing the step, but the 20 s of excluded
  /// intervals then drove wrong GNSS exclusions and 22 misleading epochs; with the whole
  /// interval excluded the biases absorb the step and the run is unavailable, not misleading,
  /// after the fault (see estimator/README.md).
  bool imu_exclusion_keeps_bias_rows = false;
  /// A pending Gauss-Newton step (IntegrityReport::pending_step_h_m) larger than this is said
  /// in the report's reason.
  double pending_step_note_m = 0.01;
  /// The multi-row faults (a satellite's bias over the window, an IMU step) may also be detected
  /// by the other blocks' tests in the modes that hold those blocks fault-free
  /// (integrity::BlockSpec::other_tests_detect). The IMU block alone has little redundancy
  /// (Σ r ≈ 1–3 over the window, 0 for a few epochs after start or after an exclusion, when
  /// its test cannot detect anything and the I mode's bound is infinite); an IMU step also
  /// moves the GNSS and vision residuals. Off by default: on the full sports field's
  /// vision+imu mode (seed 1, 700-720 s) the window, with its vision frames and IMU intervals
  /// excluded, drifted 3-30 m from the truth while every final test passed and the covariance
  /// said 0.3 m (SPP 0.2-0.6 m); with this on, that gave 29 misleading epochs (HPEB 2.4 m), with
  /// it off the I mode's infinite bound made them unavailable. The bound is valid for the step
  /// model in the current window; the drift is not of that model (docs/integrity.md).
  bool other_tests_detect = false;
  PebVariant peb = PebVariant::kFused;
  /// Also the paper variant's PEB (eqs. 23–29) on each epoch's final solution, reported beside
  /// the main one (IntegrityReport::hpeb_paper ...). The tests, the FDE loop and the solution do
  /// not depend on the variant (the detector is the same), so one run gives both: imgiv table.
  bool paper_peb_alongside = false;
  /// Also ARAIM's solution-separation HPL/VPL on each epoch's final solution
  /// (integrity/separation_protection_level.h), reported beside the PEB
  /// (IntegrityReport::hpl_ss ...): one sub-solution per satellite of the G-faulty modes and one
  /// per I, V, IV mode (estimator/src/integrity_separation.h), with the PEB's risk allocation.
  bool solution_separation = false;
  /// kSeparation (`--exclusion separation`): the FDE loop excludes by solution separation
  /// instead of the χ² tests (estimator/src/integrity_separation.h; implies
  /// solution_separation). A separation alarm of a round makes its candidates — each
  /// satellite (all its measurement rows in the window), the test window's IMU rows, every
  /// vision row — be tested on their own χ², and the consistent one is excluded the way the χ²
  /// exclusion excludes rows; the level after exclusion is the next round's, with the rows
  /// gone from the modes. The χ² tests are still evaluated and reported, and a failed one
  /// still makes the PEB unavailable.
  ExclusionRule exclusion_rule = ExclusionRule::kChiSquare;

  /// Independent samples per hour, 3600 / error_correlation_s (at least 1).
  double samplesPerHour() const { return std::max(1.0, 3600.0 / error_correlation_s); }
  /// The risk numbers per epoch, as the monitor uses them: `risk` (kPerEpoch) or `risk`
  /// converted with samplesPerHour() (kPerHour); the P_MD limit `p_md` set into it.
  integrity::RiskConfig perEpochRisk() const {
    integrity::RiskConfig r = risk_unit == RiskUnit::kPerHour ? risk.perEpochFromPerHour(samplesPerHour(), convert_priors) : risk;
    r.p_md_limit = p_md;
    return r;
  }
};

struct BlockTestReport {
  std::string block;  // "gnss", "imu", "vision"
  double statistic = 0.0;
  double threshold = 0.0;
  int dof = 0;
  bool failed = false;
};

struct ModePebReport {
  std::string mode;  // "none", "G", "I", ...
  double hpeb = 0.0, vpeb = 0.0;
};

/// The I mode's worst IMU fault at a keyframe (integrity::WorstFault of the IMU block's step
/// subspaces, fused variant; docs/integrity.md, "Worst-case directions"): a constant step of the
/// accelerometer and gyroscope in the IMU body frame over the intervals from keyframes_back
/// keyframes before the newest to the newest, the direction that maximizes |(K u)_q|² / d_u on
/// the horizontal axis q of the largest slope. vector: accelerometer x, y, z [m/s²] and gyroscope
/// x, y, z [rad/s] scaled to Euclidean norm 1 (its sign is arbitrary: −vector is as bad).
struct ImuWorstStep {
  bool valid = false;  // false: no finite worst (the I mode not bounded by subspaces, or ∞)
  std::array<double, 6> vector{};
  int keyframes_back = 0;  // 0: the step is in the newest interval only
  char axis = 'E';         // 'E' or 'N'
  double slope = 0.0;      // |(K u)_q| / √d_u of the unit step
};

/// One row of a measurement fault's profile (MeasurementWorstFault).
struct WorstFaultRow {
  double t_s = 0.0;       // the row's keyframe time (GPS seconds, as the epoch's time)
  char kind = 'p';        // GNSS: 'p' pseudorange, 'd' Doppler; vision: 'x', 'y' of an observation
  std::int64_t id = -1;   // GNSS: the satellite (RowInfo::id); vision: the feature
  double whitened = 0.0;  // u on the row (‖u‖ = 1 over the rows)
  double value = 0.0;     // u σ of the row: m (pseudorange), m/s (Doppler, range rate); vision: the residual's units
};

/// The G or V mode's worst measurement fault at a keyframe (integrity::WorstGroupFault, and for
/// V also the camera offset's WorstFault; fused variant; docs/integrity.md, "Worst-case
/// directions"): the group of rows (a satellite's pseudorange and Doppler rows of the test
/// window; a feature's rows, a frame's, or the camera's offset) and the whitened u on them
/// that maximizes |(K u)_q|² / d_u on the horizontal axis q of the largest slope, ‖u‖ = 1 (its
/// sign arbitrary: −u is as bad).
struct MeasurementWorstFault {
  bool valid = false;  // false: no finite worst (no group solved exactly, or ∞)
  std::string group;   // "G05"; "feature 17", "frame 1234.500" (keyframe time), "camera offset"
  char axis = 'E';     // 'E' or 'N'
  double slope = 0.0;  // |(K u)_q| / √d_u of the unit u
  std::vector<WorstFaultRow> rows;  // in row order
};

struct IntegrityReport {
  bool evaluated = false;
  std::string reason;                     // why not evaluated
  std::vector<BlockTestReport> first_tests;  // before any exclusion
  std::vector<BlockTestReport> tests;        // after the FDE loop (= first_tests without exclusion)
  bool fault_detected = false;            // some first test failed
  bool fault_remaining = false;           // some final test still fails
  std::vector<std::string> excluded;      // "gnss:G07", "imu:123", "vision:frame 456" / "vision:17 features"
  std::vector<ModePebReport> modes;       // allocated modes
  /// N_sat of the risk allocation: the satellites of the test window; 0 when it has no GNSS row
  /// (an outage), and then no GNSS mode is allocated (modes: none, I, V, IV).
  int num_satellites = 0;
  double risk_total = 0.0;                // integrity::riskBudget(allocation).total, per epoch
  double hpeb = std::numeric_limits<double>::infinity();
  double vpeb = std::numeric_limits<double>::infinity();
  bool available = false;                 // evaluated and HPEB < HAL (and VPEB < VAL)
  /// Distance of the reported position from the linearized optimum that the tests and bounds
  /// describe, |G H⁻¹ g| horizontal and vertical [m]; included in hpeb, vpeb and the modes'.
  double pending_step_h_m = 0.0;
  double pending_step_v_m = 0.0;
  // The paper variant on the same final solution (paper_peb_alongside, or peb = kPaper).
  bool paper_evaluated = false;
  double hpeb_paper = std::numeric_limits<double>::infinity();
  double vpeb_paper = std::numeric_limits<double>::infinity();
  bool available_paper = false;
  // Solution separation on the same final solution (solution_separation).
  bool separation_evaluated = false;
  double hpl_ss = std::numeric_limits<double>::infinity();
  double vpl_ss = std::numeric_limits<double>::infinity();
  bool alarm_ss = false;      // some sub-solution's separation beyond its threshold
  bool available_ss = false;  // HPL_ss < HAL (and VPL_ss < VAL), no separation alarm
  int separation_modes = 0;   // sub-solutions formed
  // On the final round: the worst IMU step over every start in the test window, and the worst
  // of the step over the whole test window (from its oldest keyframe: a fault that lasts).
  ImuWorstStep imu_worst;
  ImuWorstStep imu_worst_window;
  // The G mode's worst fault (one satellite, any vector on its rows of the test window) and the V
  // mode's (one feature, one frame or the camera's offset).
  MeasurementWorstFault gnss_worst;
  MeasurementWorstFault vision_worst;
};

}  // namespace imgiv::estimator
