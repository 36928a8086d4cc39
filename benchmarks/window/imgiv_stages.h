#pragma once
// The stages of one smoother epoch on a ReferenceWindow with imgiv's back end, as the
// benchmarks time them:
//  * gaussNewton(): `iterations` undamped Gauss-Newton steps from the initial values
//    (linearize, numeric factorization with the symbolic analysis reused, solve, retract),
//    with the time of linearization and of factorization + solve + retract kept apart;
//  * integrity(): at the solution (the system linearized and factorized there): the
//    selected inverse, Marginals, FusedAnalysis (newest-position covariance, hat rows, all
//    leverages, post-fit residuals) and evaluateFused (block tests, max slopes, PEB);
//  * integrityWithSlopeBounds(): the same with the conservative slope bounds |K|/r (no solves);
//  * marginalizeOldest(): core's Schur marginalization of the oldest keyframe's states and
//    the landmarks anchored in it.
#include <chrono>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "fresh_factorization.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/selected_inverse.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/integrity/fault_detection.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/protection_level.h"
#include "imgiv/integrity/risk_allocation.h"
#include "reference_window.h"

namespace imgiv::bench {

class ImgivStages {
 public:
  explicit ImgivStages(const ReferenceWindow& window, int iterations = 4)
      : w_(window), iterations_(iterations), values_(window.initial), system_(window.graph, window.initial) {
    system_.linearize(values_);
    chol_.analyze(system_, w_.ordering);
    G_ = Eigen::MatrixXd::Zero(3, system_.dimension());
    const int b = system_.blockIndex(w_.newest_position);
    G_.middleCols(system_.blockOffset(b), 3).setIdentity();
    allocation_ = integrity::allocateRisk(integrity::RiskConfig{});
    touching_ = factorsTouching(w_.graph, marginalizedKeys());
    delta_.resize(system_.dimension());
  }

  struct GnTimes {
    double linearize_s = 0, factor_solve_s = 0;
  };

  /// Gauss-Newton from the initial values; returns the cost at the final values.
  double gaussNewton(GnTimes* times = nullptr) {
    using Clock = std::chrono::steady_clock;
    values_ = w_.initial;
    for (int it = 0; it < iterations_; ++it) {
      const auto t0 = Clock::now();
      system_.linearize(values_);
      const auto t1 = Clock::now();
      chol_.factorize(system_);
      delta_ = -system_.gradient();
      chol_.solveInPlace(delta_);
      retractSystem(system_, delta_, values_);
      const auto t2 = Clock::now();
      if (times) {
        times->linearize_s += std::chrono::duration<double>(t1 - t0).count();
        times->factor_solve_s += std::chrono::duration<double>(t2 - t1).count();
      }
    }
    return w_.graph.error(values_);
  }

  /// Linearize and factorize at the current values (the solution after gaussNewton()).
  void prepareIntegrity() {
    // Every factor evaluated, as after a step that moved every variable (repeated at the same
    // values in the timing loops, where the kept linearizations would make it almost free).
    system_.forgetLinearizations();
    system_.linearize(values_);
    bench::factorizeAfresh(chol_, system_);  // repeated at the same values in the timing loops
  }

  /// Everything the integrity monitor needs from the factorization; returns the HPEB.
  double integrity(integrity::EpochIntegrity* out = nullptr) {
    selected_.compute();
    Marginals marginals(system_, selected_);
    integrity::FusedAnalysis fa(marginals, G_);
    std::vector<integrity::BlockSpec> specs;
    for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
      integrity::BlockSpec s;
      s.block = b;
      s.test_rows = fa.rowsOf(b);
      specs.push_back(std::move(s));
    }
    integrity::EpochIntegrity ei = integrity::evaluateFused(fa, specs, allocation_, 10.0);
    const double hpeb = ei.levels.hpeb;
    if (out) *out = std::move(ei);
    return hpeb;
  }

  /// The same with the conservative slope bounds |K_qm| / r_m (FusedAnalysis::rowSlopeBounds,
  /// no solves) in place of the exact max slopes: block tests, λ_a, PEB; returns the HPEB.
  double integrityWithSlopeBounds(integrity::ProtectionLevels* out = nullptr) {
    selected_.compute();
    Marginals marginals(system_, selected_);
    integrity::FusedAnalysis fa(marginals, G_);
    std::vector<integrity::SensorFaultTerm> terms;
    for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
      const std::vector<int> rows = fa.rowsOf(b);
      const integrity::BlockTest t = integrity::testBlock(b, rows, fa.residuals(), fa.redundancies(), 1e-5);
      integrity::SensorFaultTerm term;
      term.block = b;
      term.lambda_a = integrity::minimumDetectableNonCentrality(t, 1e-3);
      term.max_slope = integrity::maxSlope(fa.rowSlopeBounds(rows));
      terms.push_back(term);
    }
    integrity::ProtectionLevels pl = integrity::computeProtectionLevels(allocation_, fa.positionSigma(), terms, 10.0);
    const double hpeb = pl.hpeb;
    if (out) *out = std::move(pl);
    return hpeb;
  }

  std::vector<Key> marginalizedKeys() const {
    std::vector<Key> keys = w_.oldest;
    keys.insert(keys.end(), w_.oldest_landmarks.begin(), w_.oldest_landmarks.end());
    return keys;
  }
  /// Schur marginalization of the oldest keyframe at the current values.
  MarginalizationResult marginalizeOldest() const {
    return marginalize(w_.graph, values_, touching_, marginalizedKeys());
  }

  const Values& values() const { return values_; }
  const SparseLinearSystem& system() const { return system_; }
  CholmodFactorization& factorization() { return chol_; }
  SelectedInverse& selectedInverse() { return selected_; }
  const Eigen::MatrixXd& G() const { return G_; }
  int iterations() const { return iterations_; }

 private:
  const ReferenceWindow& w_;
  int iterations_;
  Values values_;
  SparseLinearSystem system_;
  CholmodFactorization chol_;
  SelectedInverse selected_{chol_};
  Eigen::MatrixXd G_;
  integrity::RiskAllocation allocation_;
  std::vector<FactorHandle> touching_;
  Eigen::VectorXd delta_;
};

}  // namespace imgiv::bench
