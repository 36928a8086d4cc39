#pragma once
// PriorFactor<T>: e = local(prior, x) (ManifoldTraits<T>::local, so x = prior ⊕ e), on any
// variable type; rows in SensorBlock::kPrior. The linear prior left by marginalization is
// core's, not this.
#include <memory>

#include "imgiv/core/factor.h"
#include "imgiv/factors/manifold_jacobians.h"

namespace imgiv::factors {

template <class T>
class PriorFactor : public Factor {
 public:
  using shared_ptr = std::shared_ptr<PriorFactor>;
  PriorFactor(Key key, const T& prior, NoiseModel::shared_ptr noise, std::int64_t block_id = -1,
              RobustLoss::shared_ptr loss = nullptr)
      : Factor({key}, std::move(noise), SensorBlock::kPrior, block_id, std::move(loss)),
        prior_(prior) {}

  const T& prior() const { return prior_; }

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    using MJ = ManifoldJacobians<T>;
    const T& x = values.at<T>(keys()[0]);
    const typename MJ::Tangent e = MJ::local(prior_, x);
    if constexpr (MJ::N == 1) {
      // Scalar copies: GCC 12's -Warray-bounds misfires on Eigen's packet copy of a 1×1.
      error[0] = e[0];
      if (H) (*H)[0](0, 0) = MJ::localJacobianWrtSecond(prior_, x)(0, 0);
    } else {
      error = e;
      if (H) (*H)[0] = MJ::localJacobianWrtSecond(prior_, x);
    }
    return true;
  }

 private:
  T prior_;
};

}  // namespace imgiv::factors
