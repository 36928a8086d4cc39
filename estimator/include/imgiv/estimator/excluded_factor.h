#pragma once
// A factor removed by fault exclusion but kept in the graph: the same residual and Jacobians
// as the wrapped factor, its covariance multiplied by scale² (so its information is scale⁻²
// of the original: negligible), and its rows in SensorBlock::kOther so that no block test
// sees them. Keeping it holds the window's structure (the symbolic analysis is reused) and
// its rank (an IMU interval or a landmark that loses its only factor would leave a variable
// unconstrained).
#include <memory>

#include "imgiv/core/factor.h"

namespace imgiv::estimator {

class ExcludedFactor : public Factor {
 public:
  ExcludedFactor(Factor::shared_ptr excluded, double scale);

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

}  // namespace imgiv::estimator
