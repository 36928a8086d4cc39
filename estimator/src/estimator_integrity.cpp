// The integrity step of a keyframe (integrity_options.h): block tests over the last M
// keyframes, the FDE loop, and the PEB of the allocated fault modes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include <boost/math/distributions/normal.hpp>

#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/estimator/estimator.h"
#include "imgiv/factors/excluded_factor.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/pseudorange_factor.h"
#include "imgiv/gnss/satellite_id.h"
#include "imgiv/integrity/exclusion.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "measurement_factors.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;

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

std::string satelliteName(std::int64_t id) {
  try {
    return gnss::SatelliteId::fromIndex(id).toString();
  } catch (const std::exception&) {
    return std::to_string(id);
  }
}

// Rows of the system per sensor block whose factor belongs to a keyframe ≥ k_min.
struct WindowRows {
  std::map<SensorBlock, std::vector<int>> test_rows;
  std::map<std::int64_t, std::vector<int>> satellite_pr_rows;  // pseudorange rows per satellite
  std::set<std::int64_t> satellites;
  std::vector<int> newest_vision_rows, newest_imu_rows;
  std::vector<int> newest_pr_rows;  // pseudorange rows of the newest keyframe
  std::vector<double> newest_pr_scale;  // σ_w / σ_total of each (paper variant: no error states)
  std::set<int> newest_systems;     // their receiver clocks (0 G, 1 R, 2 E, 3 C)
  // IMU sensor steps over the test window: accelerometer x, y, z, all; gyroscope x, y, z, all.
  std::vector<integrity::FaultDirection> imu_steps = std::vector<integrity::FaultDirection>(8);
};

// A step δa of the accelerometer (δω of the gyroscope) during interval [i, j] shifts the
// pre-integrated measurements as a bias change would (Forster eq. 44): Δα += ∂Δα/∂b_a δa,
// Δβ += ∂Δβ/∂b_a δa, ΔR ≈ ΔR Exp(∂Δθ/∂b_g δω), so the residual moves by minus those; the
// bias rows do not move. Whitened with the factor's noise.
void appendImuSteps(const factors::ImuFactor& f, int row0, std::vector<integrity::FaultDirection>& steps) {
  const factors::ImuPreintegration& pim = f.preintegration();
  for (int d = 0; d < 8; ++d) {
    const bool gyro = d >= 4;
    const Eigen::Vector3d axis = (d % 4 == 3) ? Eigen::Vector3d::Ones().eval() : Eigen::Vector3d::Unit(d % 4).eval();
    Eigen::VectorXd u = Eigen::VectorXd::Zero(15);
    if (!gyro) {
      u.segment<3>(0) = -pim.dAlphaDba() * axis;
      u.segment<3>(3) = -pim.dBetaDba() * axis;
    } else {
      u.segment<3>(0) = -pim.dAlphaDbg() * axis;
      u.segment<3>(3) = -pim.dBetaDbg() * axis;
      u.segment<3>(6) = -pim.dThetaDbg() * axis;
    }
    f.noiseModel().whitenInPlace(u);
    integrity::FaultDirection& s = steps[static_cast<std::size_t>(d)];
    const Eigen::Index n0 = s.values.size();
    s.values.conservativeResize(n0 + 15);
    s.values.tail(15) = u;
    for (int r = 0; r < 15; ++r) s.rows.push_back(row0 + r);
  }
}

}  // namespace

void Estimator::evaluateIntegrity(std::uint64_t k, EpochResult& r, NonlinearOptimizer& solved) {
  const IntegrityOptions& io = opt_.integrity;
  IntegrityReport& rep = r.integrity;
  const std::uint64_t k_min = k + 1 >= static_cast<std::uint64_t>(io.window_epochs)
                                  ? k + 1 - static_cast<std::uint64_t>(io.window_epochs)
                                  : 0;
  const boost::math::normal unit;
  const double w_threshold = boost::math::quantile(boost::math::complement(unit, io.p_fa / 2.0));

  std::vector<integrity::BlockTest> first;
  // The final tests of the keyframe; a block that still fails keeps its measurements out of the
  // marginalization prior (marginalizeOldest).
  auto recordFinalTests = [&](const std::vector<integrity::BlockTest>& tests) {
    rep.evaluated = true;
    for (const auto& t : first) rep.first_tests.push_back(toReport(t));
    for (const auto& t : tests) rep.tests.push_back(toReport(t));
    unresolved_fault_blocks_.clear();
    for (const auto& t : tests)
      if (t.failed) unresolved_fault_blocks_.insert(t.block);
  };
  // Each round's system is the last solve's (linearized at its solution; the LM factorization
  // was damped, so it is factorized again undamped): no second build and symbolic analysis.
  NonlinearOptimizer* last_solve = &solved;
  std::unique_ptr<NonlinearOptimizer> resolve;
  for (int round = 0;; ++round) {
    std::unique_ptr<Marginals> owned_marginals;
    if (last_solve->system() != nullptr) {
      last_solve->factorization().factorize(*last_solve->system());
      owned_marginals = std::make_unique<Marginals>(*last_solve->system(), last_solve->factorization());
    } else {
      owned_marginals = std::make_unique<Marginals>(graph_, values_);
    }
    const Marginals& marginals = *owned_marginals;
    const SparseLinearSystem& sys = marginals.system();
    WindowRows wr;
    const auto& handles = sys.factorHandles();
    // Satellites with a measurement (not excluded) in the test window. The error-state process
    // rows of a satellite without one (all its rows excluded) are left out of the GNSS test and
    // its fault candidates: the states are then seen only through the excluded factors, so such
    // a row has no redundancy (d_u = 0) and a position effect at the excluded factors' 1e-8
    // weight, a slope 0/0 that made the G mode's PEB infinite after every satellite exclusion.
    std::set<std::int64_t> measured;
    for (std::size_t i = 0; i < handles.size(); ++i) {
      const Factor* f = graph_.at(handles[i]).get();
      const auto it = factor_keyframe_.find(f);
      if (it != factor_keyframe_.end() && it->second >= k_min && isGnssMeasurement(f)) measured.insert(f->blockId());
    }
    for (std::size_t i = 0; i < handles.size(); ++i) {
      const Factor* f = graph_.at(handles[i]).get();
      const auto it = factor_keyframe_.find(f);
      if (it == factor_keyframe_.end() || it->second < k_min) continue;
      if (f->block() == SensorBlock::kGnss && !isGnssMeasurement(f) && !measured.count(f->blockId())) continue;
      const int r0 = sys.factorRowOffset(static_cast<int>(i));
      for (int j = 0; j < f->dim(); ++j) {
        wr.test_rows[f->block()].push_back(r0 + j);
        if (it->second != k) continue;
        if (f->block() == SensorBlock::kVision) wr.newest_vision_rows.push_back(r0 + j);
        if (f->block() == SensorBlock::kImu) wr.newest_imu_rows.push_back(r0 + j);
      }
      if (auto* imu = dynamic_cast<const factors::ImuFactor*>(f)) appendImuSteps(*imu, r0, wr.imu_steps);
      if (const factors::PseudorangeFactor* pr = asPseudorange(f)) {
        wr.satellite_pr_rows[f->blockId()].push_back(r0);
        wr.satellites.insert(f->blockId());
        if (it->second == k) {
          wr.newest_pr_rows.push_back(r0);
          double scale = 1.0;
          if (auto* c = dynamic_cast<const factors::CorrelatedPseudorangeFactor*>(f)) {
            const double sw = sys.rowInfo()[static_cast<std::size_t>(r0)].sigma;
            scale = sw / std::hypot(sw, c->correlatedSigma());
          }
          wr.newest_pr_scale.push_back(scale);
          wr.newest_systems.insert(pr->measurement().system);
        }
      }
    }
    const Eigen::MatrixXd G = positionMap(sys, k);
    const integrity::FusedAnalysis analysis(marginals, G);

    // Block specs: single-row faults of the test rows, and for GNSS a constant bias of each
    // satellite over the test window (a step that lasts).
    std::vector<integrity::BlockSpec> specs;
    for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
      integrity::BlockSpec spec;
      spec.block = b;
      spec.test_rows = wr.test_rows[b];
      spec.p_fa = io.p_fa;
      spec.p_md = io.p_md;
      spec.other_tests_detect = io.other_tests_detect;
      if (b == SensorBlock::kGnss)
        for (const auto& [sat, rows] : wr.satellite_pr_rows)
          if (rows.size() > 1) spec.extra_faults.push_back(integrity::constantBiasFault(sys, rows));
      if (b == SensorBlock::kImu && !spec.test_rows.empty()) {
        spec.single_row_faults = false;
        spec.extra_faults = wr.imu_steps;
      }
      specs.push_back(std::move(spec));
    }
    integrity::RiskConfig risk = io.risk;
    risk.num_satellites = std::max<int>(1, static_cast<int>(wr.satellites.size()));
    if (specs[2].test_rows.empty()) risk.p_vision = 0.0;
    const integrity::RiskAllocation allocation = integrity::allocateRisk(risk);

    // Eqs. (23)–(29): each sensor's newest rows solved alone for the states the paper names:
    // IMU → x_k (P Q V B of k), camera → p_k, pseudorange → [p_k, the clocks it uses].
    auto evaluatePaperVariant = [&]() {
      auto columnsOf = [&](Key key) {
        std::vector<int> c;
        const int b = sys.blockIndex(key);
        for (int j = 0; j < sys.blockDim(b); ++j) c.push_back(sys.blockOffset(b) + j);
        return c;
      };
      auto gOf = [&](const std::vector<int>& cols) {
        Eigen::MatrixXd g(3, static_cast<int>(cols.size()));
        for (std::size_t j = 0; j < cols.size(); ++j) g.col(static_cast<int>(j)) = G.col(cols[j]);
        return g;
      };
      std::vector<integrity::PaperSensorModel> models;
      if (!wr.newest_imu_rows.empty()) {
        std::vector<int> cols;
        for (Key key : {P(k), Q(k), V(k), B(k)}) {
          const auto c = columnsOf(key);
          cols.insert(cols.end(), c.begin(), c.end());
        }
        models.push_back({SensorBlock::kImu, wr.newest_imu_rows, cols, gOf(cols), {}});
      }
      if (wr.newest_vision_rows.size() >= 4) {
        const auto cols = columnsOf(P(k));
        models.push_back({SensorBlock::kVision, wr.newest_vision_rows, cols, gOf(cols), {}});
      }
      {
        const std::vector<int>& pr_rows = wr.newest_pr_rows;
        std::vector<int> cols = columnsOf(P(k));
        const auto clk = columnsOf(C(k));
        for (int s : wr.newest_systems) cols.push_back(clk[static_cast<std::size_t>(s)]);
        // Solved alone, a pseudorange's noise is its whole error: the multipath and atmosphere
        // that the smoother carries as states go back into its σ (row_weight_scale).
        if (pr_rows.size() >= cols.size())
          models.push_back({SensorBlock::kGnss, pr_rows, cols, gOf(cols), wr.newest_pr_scale});
      }
      const integrity::PaperModeResult paper = integrity::paperMode(sys, models);
      return integrity::evaluatePaper(analysis, paper, specs, allocation, io.hal_m, io.val_m);
    };

    integrity::EpochIntegrity ei;
    if (io.peb == PebVariant::kPaper) {
      try {
        ei = evaluatePaperVariant();
      } catch (const std::exception& e) {
        rep.reason = std::string("paper variant: ") + e.what();
        reportState(k, r, &marginals);
        return;
      }
    } else {
      ei = integrity::evaluateFused(analysis, specs, allocation, io.hal_m, io.val_m);
    }
    if (round == 0) {
      first = ei.tests;
      rep.fault_detected = ei.anyFailed();
    }

    // FDE: the failed block with the largest statistic / threshold.
    const integrity::BlockTest* worst = nullptr;
    for (const auto& t : ei.tests)
      if (t.failed && (!worst || t.statistic / t.threshold > worst->statistic / worst->threshold)) worst = &t;
    if (!worst || !io.exclusion || round >= io.max_exclusions) {
      recordFinalTests(ei.tests);
      rep.fault_remaining = ei.anyFailed();
      // The tests and bounds are those of the linearized optimum x̂ = x − H⁻¹g; the reported
      // state is x. Where the solve stopped short of x̂ (a stalled LM), the newest position is
      // off x̂ by G H⁻¹ g, and |p − p_true| ≤ |p − p̂| + |p̂ − p_true|: that distance is added
      // to every bound (under 1 mm at a converged solve: 0.7 mm at most on the 60 s fault-free run).
      Eigen::VectorXd step = -sys.gradient();
      marginals.factorization().solveInPlace(step);
      const Eigen::Vector3d pending = G * step;
      rep.pending_step_h_m = pending.head<2>().norm();
      rep.pending_step_v_m = std::fabs(pending(2));
      rep.hpeb = ei.levels.hpeb + rep.pending_step_h_m;
      rep.vpeb = ei.levels.vpeb + rep.pending_step_v_m;
      const bool within_limits = rep.hpeb < io.hal_m && !(rep.vpeb >= io.val_m);
      rep.available = ei.levels.available && within_limits && !rep.fault_remaining;
      for (const auto& m : ei.levels.modes)
        rep.modes.push_back({m.mode.name(), m.hpeb + rep.pending_step_h_m, m.vpeb + rep.pending_step_v_m});
      if (io.peb == PebVariant::kPaper) {
        rep.paper_evaluated = true;
        rep.hpeb_paper = rep.hpeb;
        rep.vpeb_paper = rep.vpeb;
        rep.available_paper = rep.available;
      } else if (io.paper_peb_alongside) {
        // Same tests and solution; only the covariance and slopes of the PEB differ.
        try {
          const integrity::EpochIntegrity pe = evaluatePaperVariant();
          rep.paper_evaluated = true;
          rep.hpeb_paper = pe.levels.hpeb + rep.pending_step_h_m;
          rep.vpeb_paper = pe.levels.vpeb + rep.pending_step_v_m;
          rep.available_paper = pe.levels.available && rep.hpeb_paper < io.hal_m && !(rep.vpeb_paper >= io.val_m) &&
                                !rep.fault_remaining;
        } catch (const std::exception& e) {
          rep.reason = std::string("paper variant: ") + e.what();
        }
      }
      reportState(k, r, &marginals);
      if (rep.fault_remaining) rep.reason = "fault detected and not excluded";
      else if (rep.pending_step_h_m > io.pending_step_note_m || rep.pending_step_v_m > io.pending_step_note_m)
        rep.reason = "solve not converged: the position is " + fixedMetres(rep.pending_step_h_m) + " (H), " +
                     fixedMetres(rep.pending_step_v_m) + " (V) from the linearized optimum, added to the bounds";
      return;
    }

    // Choose what to exclude.
    std::vector<int> rows_out;
    std::string what;
    const Eigen::VectorXd& e = analysis.residuals();
    const Eigen::VectorXd& red = analysis.redundancies();
    if (worst->block == SensorBlock::kVision) {
      std::vector<int> big;
      for (int row : worst->rows)
        if (red(row) > 1e-6 && std::fabs(e(row)) / std::sqrt(red(row)) > w_threshold) big.push_back(row);
      int newest_big = 0;
      for (int row : wr.newest_vision_rows)
        if (std::find(big.begin(), big.end(), row) != big.end()) ++newest_big;
      if (!wr.newest_vision_rows.empty() && 2 * newest_big > static_cast<int>(wr.newest_vision_rows.size())) {
        rows_out = wr.newest_vision_rows;
        what = "vision:frame " + std::to_string(k);
      } else if (!big.empty()) {
        rows_out = big;
        what = "vision:" + std::to_string(big.size()) + " rows";
      }
    }
    if (rows_out.empty()) {
      const integrity::ExclusionCandidate c = integrity::largestNormalizedResidual(worst->rows, e, red, sys.rowInfo());
      if (c.row < 0) {
        // No redundancy left to locate the fault: report it, no exclusion.
        recordFinalTests(ei.tests);
        rep.fault_remaining = true;
        rep.reason = "fault detected, no redundancy to exclude it";
        reportState(k, r, &marginals);
        return;
      }
      if (worst->block == SensorBlock::kGnss) {
        // The satellite: all its GNSS rows (pseudorange and Doppler) in the test window.
        for (int row : worst->rows)
          if (sys.rowInfo()[static_cast<std::size_t>(row)].id == c.id) rows_out.push_back(row);
        what = "gnss:" + satelliteName(c.id);
      } else if (worst->block == SensorBlock::kImu) {
        rows_out = {c.row};
        what = "imu:interval " + std::to_string(c.id);
      } else {
        rows_out = c.group;
        what = "vision:feature " + std::to_string(c.id);
      }
    }
    for (FactorHandle h : integrity::factorsOfRows(sys, rows_out)) {
      Factor::shared_ptr f = graph_.at(h);
      // A satellite's error-state process rows are not measurements: they stay.
      if (worst->block == SensorBlock::kGnss && !isGnssMeasurement(f.get())) continue;
      factor_keyframe_.erase(f.get());
      graph_.remove(h);
      const int kept_from = io.imu_exclusion_keeps_bias_rows && dynamic_cast<const factors::ImuFactor*>(f.get()) ? 9 : -1;
      graph_.add(std::make_shared<factors::ExcludedFactor>(std::move(f), io.exclusion_sigma_scale, kept_from));
    }
    rep.excluded.push_back(what);
    // Re-solve with the exclusion.
    resolve = std::make_unique<NonlinearOptimizer>(optimizerParams());
    optimizeWindow(*resolve);
    last_solve = resolve.get();
  }
}

}  // namespace imgiv::estimator
