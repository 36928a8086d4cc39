#pragma once
// LinearPriorFactor: the Gaussian prior left by marginalization, on the variables that
// shared factors with the marginalized ones:
//   e(x) = r0 + R · [x₁ ⊖ x̄₁; …; x_k ⊖ x̄_k],
// x̄ the linearization points, held fixed (first-estimate Jacobians: R is constant, so the
// prior's information never changes with later estimates). Rows are already whitened.
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor.h"

namespace imgiv {

class LinearPriorFactor final : public Factor {
 public:
  /// keys with their linearization points in linearization_points; R has Σ dim(key)
  /// columns in the order of keys; r0 one entry per row of R.
  LinearPriorFactor(std::vector<Key> keys, const Values& linearization_points, Eigen::MatrixXd R,
                    Eigen::VectorXd r0);

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override;

  /// RᵀR (the rows are already whitened and R is constant): H's part from this prior.
  const Eigen::MatrixXd* constantGram() const override { return &gram_; }

  const Eigen::MatrixXd& R() const { return R_; }
  const Eigen::VectorXd& r0() const { return r0_; }
  const Values& linearizationPoints() const { return points_; }

 private:
  Values points_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd r0_;
  Eigen::MatrixXd gram_;  // RᵀR
  std::vector<int> offsets_;
};

}  // namespace imgiv
