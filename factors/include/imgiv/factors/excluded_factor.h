#pragma once
// A factor removed by fault exclusion but kept in the graph: the same residual and Jacobians
// as the wrapped factor, its covariance D Σ D with D = diag(scale, ..., scale, 1, ..., 1)
// (so the excluded rows keep scale⁻² of their information: negligible), and its rows in
// SensorBlock::kOther so that no block test
// sees them. Keeping it holds the window's structure (the symbolic analysis is reused) and
// its rank (an IMU interval or a landmark that loses its only factor would leave a variable
// unconstrained). The wrapped factor must not change once wrapped: the wrapper's stamp
// (Factor::revision) is its own and does not follow the wrapped factor's.
#include <memory>

#include "imgiv/core/factor.h"

namespace imgiv::factors {

class ExcludedFactor : public Factor {
 public:
  /// Rows [kept_from, dim) keep their σ (kept_from < 0: none): an excluded IMU interval keeps
  /// its bias random-walk rows (9..14), or the biases could absorb the sensor fault by jumping
  /// and would be wrong by the fault's size once it ends.
  ExcludedFactor(Factor::shared_ptr excluded, double scale, int kept_from = -1);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    return excluded_->evaluateError(values, error, H);
  }

  const Factor& excluded() const { return *excluded_; }
  /// The block the rows belonged to before the exclusion.
  SensorBlock originalBlock() const { return excluded_->block(); }

 private:
  Factor::shared_ptr excluded_;
};

}  // namespace imgiv::factors
