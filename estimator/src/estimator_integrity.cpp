// The integrity step of a keyframe (integrity_options.h): the FDE loop of rounds (evaluate,
// exclude the worst failed block's culprit, re-solve), each an IntegrityRound
// (integrity_round.h), and the bounds of the final round.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "imgiv/estimator/estimator.h"
#include "imgiv/factors/excluded_factor.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/integrity/exclusion.h"
#include "imu_worst_step.h"
#include "measurement_worst_fault.h"
#include "integrity_round.h"
#include "integrity_separation.h"
#include "measurement_factors.h"

namespace imgiv::estimator {

namespace {

const char* blockName(SensorBlock b) {
  switch (b) {
    case SensorBlock::kGnss: return "gnss";
    case SensorBlock::kImu: return "imu";
    case SensorBlock::kVision: return "vision";
    default: return "other";
  }
}

std::string fixedMetres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f m", m);
  return buf;
}

BlockTestReport toReport(const integrity::BlockTest& t) {
  return {blockName(t.block), t.statistic, t.threshold, t.dof, t.failed};
}

// A round's solution separation, or why it could not be formed.
struct SeparationOutcome {
  bool evaluated = false;
  SeparationRound round;
  std::string error;
};

SeparationOutcome separationOf(const IntegrityRound& round, const IntegrityOptions& io) {
  SeparationOutcome out;
  try {
    out.round = solutionSeparation(round, io);
    out.evaluated = true;
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

// Solution separation's bound on the final round, the pending step added as to the PEB; a
// failure leaves it not evaluated, with its reason, and the keyframe as it is.
void reportSeparation(const SeparationOutcome& outcome, const IntegrityOptions& io, IntegrityReport& rep) {
  if (!outcome.evaluated) {
    rep.reason = "solution separation: " + outcome.error;
    return;
  }
  const integrity::SeparationLevels& ss = outcome.round.levels;
  rep.separation_evaluated = true;
  rep.separation_modes = static_cast<int>(ss.thresholds.size());
  rep.hpl_ss = ss.hpl + rep.pending_step_h_m;
  rep.vpl_ss = ss.vpl + rep.pending_step_v_m;
  rep.alarm_ss = ss.fault_detected;
  rep.available_ss = !ss.fault_detected && rep.hpl_ss < io.hal_m && !(rep.vpl_ss >= io.val_m);
}

// The bounds of the final round into rep: each mode's PEB plus the distance from the reported
// state to the linearized optimum, and the paper's variant and solution separation (ss, when
// the round has it already) beside it when asked.
void reportBounds(const IntegrityRound& round, const integrity::EpochIntegrity& ei, const IntegrityOptions& io,
                  std::uint64_t k, const std::map<std::uint64_t, double>& keyframe_t, IntegrityReport& rep,
                  const SeparationOutcome* ss = nullptr) {
  // The tests and bounds are those of the linearized optimum x̂ = x − H⁻¹g; the reported state
  // is x. Where the solve stopped short of x̂ (a stalled LM), the newest position is off x̂ by
  // G H⁻¹ g, and |p − p_true| ≤ |p − p̂| + |p̂ − p_true|: that distance is added to every bound
  // (under 1 mm at a converged solve: 0.7 mm at most on the 60 s fault-free run).
  const Eigen::Vector3d pending = round.pendingStep();
  rep.pending_step_h_m = pending.head<2>().norm();
  rep.pending_step_v_m = std::fabs(pending(2));
  rep.hpeb = ei.levels.hpeb + rep.pending_step_h_m;
  rep.vpeb = ei.levels.vpeb + rep.pending_step_v_m;
  const bool within_limits = rep.hpeb < io.hal_m && !(rep.vpeb >= io.val_m);
  rep.available = ei.levels.available && within_limits && !rep.fault_remaining;
  for (const auto& m : ei.levels.modes)
    rep.modes.push_back({m.mode.name(), m.hpeb + rep.pending_step_h_m, m.vpeb + rep.pending_step_v_m});
  rep.num_satellites = round.allocation().num_satellites;
  rep.risk_total = integrity::riskBudget(round.allocation()).total;
  reportImuWorstSteps(round, ei, k, rep);
  reportMeasurementWorstFaults(round, ei, keyframe_t, rep);
  if (io.peb == PebVariant::kPaper) {
    rep.paper_evaluated = true;
    rep.hpeb_paper = rep.hpeb;
    rep.vpeb_paper = rep.vpeb;
    rep.available_paper = rep.available;
  } else if (io.paper_peb_alongside) {
    // Same tests and solution; only the covariance and slopes of the PEB differ.
    try {
      const integrity::EpochIntegrity pe = round.evaluate(PebVariant::kPaper);
      rep.paper_evaluated = true;
      rep.hpeb_paper = pe.levels.hpeb + rep.pending_step_h_m;
      rep.vpeb_paper = pe.levels.vpeb + rep.pending_step_v_m;
      rep.available_paper =
          pe.levels.available && rep.hpeb_paper < io.hal_m && !(rep.vpeb_paper >= io.val_m) && !rep.fault_remaining;
    } catch (const std::exception& e) {
      rep.reason = std::string("paper variant: ") + e.what();
    }
  }
  if (ss) reportSeparation(*ss, io, rep);
  else if (io.solution_separation) reportSeparation(separationOf(round, io), io, rep);
  if (rep.fault_remaining) rep.reason = "fault detected and not excluded";
  else if (rep.pending_step_h_m > io.pending_step_note_m || rep.pending_step_v_m > io.pending_step_note_m)
    rep.reason = "solve not converged: the position is " + fixedMetres(rep.pending_step_h_m) + " (H), " +
                 fixedMetres(rep.pending_step_v_m) + " (V) from the linearized optimum, added to the bounds";
  else if (rep.num_satellites == 0 && rep.reason.empty())
    rep.reason = "no GNSS row in the test window: the GNSS modes absent";
}

// What a round excludes, and from which block: by the χ² rule, the worst failed test's culprit;
// by separation, the consistent candidate (none: rows empty).
struct RoundExclusion {
  ExclusionChoice choice;
  SensorBlock block = SensorBlock::kOther;
};

RoundExclusion roundExclusion(const IntegrityRound& step, const integrity::BlockTest* worst, const SeparationOutcome& ss,
                              const IntegrityOptions& io) {
  if (io.exclusion_rule == ExclusionRule::kChiSquare) return {step.chooseExclusion(*worst), worst->block};
  const SeparationCandidate* c = separationExclusion(ss.round, io);
  return c ? RoundExclusion{c->exclusion, c->block} : RoundExclusion{};
}

}  // namespace

void Estimator::evaluateIntegrity(std::uint64_t k, EpochResult& r) {
  const IntegrityOptions& io = opt_.integrity;
  IntegrityReport& rep = r.integrity;
  const bool by_separation = io.exclusion_rule == ExclusionRule::kSeparation;
  std::vector<integrity::BlockTest> first;
  std::map<std::uint64_t, double> keyframe_t;  // for the worst faults' profiles
  for (const Keyframe& kf : window_) keyframe_t[kf.index] = kf.t;
  // The final tests of the keyframe; a block that still fails keeps its measurements out of the
  // marginalization prior (leaveOldest).
  auto recordFinalTests = [&](const std::vector<integrity::BlockTest>& tests) {
    rep.evaluated = true;
    for (const auto& t : first) rep.first_tests.push_back(toReport(t));
    for (const auto& t : tests) rep.tests.push_back(toReport(t));
    unresolved_fault_blocks_.clear();
    for (const auto& t : tests)
      if (t.failed) unresolved_fault_blocks_.insert(t.block);
  };
  for (int round = 0;; ++round) {
    WindowUpdate excluded = newUpdate();
    {
      // The last solve's system (linearized at its solution), factorized undamped: no second
      // build and symbolic analysis. Valid until the re-solve below.
      const Marginals marginals = smoother_.marginals();
      const IntegrityRound step(marginals, graph(), factor_keyframe_, k, positionMap(marginals.system(), k), io, keyframe_t);
      integrity::EpochIntegrity ei;
      try {
        ei = step.evaluate(io.peb);
      } catch (const std::exception& e) {
        if (io.peb != PebVariant::kPaper) throw;
        rep.reason = std::string("paper variant: ") + e.what();
        reportState(k, r, &marginals);
        return;
      }
      // With exclusion by separation, every round's sub-solutions: its alarm and its candidates.
      const SeparationOutcome ss = by_separation ? separationOf(step, io) : SeparationOutcome{};
      const bool ss_alarm = ss.evaluated && ss.round.levels.fault_detected;
      if (round == 0) {
        first = ei.tests;
        rep.fault_detected = ei.anyFailed() || ss_alarm;
      }
      // FDE: the failed block with the largest statistic / threshold, or the separation alarm.
      const integrity::BlockTest* worst = worstFailedTest(ei.tests);
      if (!(by_separation ? ss_alarm : worst != nullptr) || !io.exclusion || round >= io.max_exclusions) {
        recordFinalTests(ei.tests);
        rep.fault_remaining = ei.anyFailed();
        reportBounds(step, ei, io, k, keyframe_t, rep, by_separation ? &ss : nullptr);
        reportState(k, r, &marginals);
        return;
      }
      const RoundExclusion exclusion = roundExclusion(step, worst, ss, io);
      if (exclusion.choice.rows.empty()) {
        // No redundancy left to locate the fault (no consistent sub-solution): report it, no exclusion.
        recordFinalTests(ei.tests);
        rep.fault_remaining = true;
        if (by_separation) reportBounds(step, ei, io, k, keyframe_t, rep, &ss);
        rep.reason = by_separation ? "separation alarm, no consistent sub-solution to exclude"
                                   : "fault detected, no redundancy to exclude it";
        reportState(k, r, &marginals);
        return;
      }
      excludeRows(marginals.system(), exclusion.choice.rows, exclusion.block, excluded);
      rep.excluded.push_back(exclusion.choice.what);
    }
    // Re-solve with the exclusion: an update without new variables marginalizes nothing.
    excluded.apply(false);
    optimizeWindow();
  }
}

void Estimator::excludeRows(const SparseLinearSystem& system, const std::vector<int>& rows, SensorBlock block,
                            WindowUpdate& update) {
  const IntegrityOptions& io = opt_.integrity;
  for (FactorHandle h : integrity::factorsOfRows(system, rows)) {
    Factor::shared_ptr f = graph().at(h);
    // A satellite's error-state process rows are not measurements: they stay.
    if (block == SensorBlock::kGnss && !isGnssMeasurement(f.get())) continue;
    update.remove(h);
    // An IMU interval excluded keeps its bias random-walk rows (integrity_options.h).
    const int kept_from = io.imu_exclusion_keeps_bias_rows && f->block() == SensorBlock::kImu ? 9 : -1;
    update.add(std::make_shared<factors::ExcludedFactor>(std::move(f), io.exclusion_sigma_scale, kept_from));
  }
}

}  // namespace imgiv::estimator
