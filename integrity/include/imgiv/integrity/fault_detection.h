#pragma once
// Fault detection per sensor block, eqs. (7)–(13): the statistic is the sum of squared
// whitened post-fit residuals of the block's rows over the window (or the rows the caller
// selects, e.g. the last M epochs); its degrees of freedom are the block's redundancy
// Σ r_m rounded; the threshold is χ²⁻¹(1 − P_FA; dof) (docs/architecture.md, "Integrity").
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/row_info.h"

namespace imgiv::integrity {

struct BlockTest {
  SensorBlock block = SensorBlock::kOther;
  std::vector<int> rows;    // the rows of the statistic
  double statistic = 0.0;   // Σ e_m²
  double redundancy = 0.0;  // Σ r_m
  int dof = 0;              // round(Σ r_m)
  double p_fa = 0.0;
  double threshold = 0.0;   // +∞ when dof = 0
  bool testable = false;    // dof > 0
  bool failed = false;      // statistic > threshold
};

/// residuals, redundancies: per row of the system (FusedAnalysis::residuals(), redundancies()).
BlockTest testBlock(SensorBlock block, const std::vector<int>& rows, const Eigen::VectorXd& residuals,
                    const Eigen::VectorXd& redundancies, double p_fa);

/// λ_a of a block test for a missed-detection probability: P(χ²(dof, λ_a) < T) = P_MD.
double minimumDetectableNonCentrality(const BlockTest& test, double p_md);

}  // namespace imgiv::integrity
