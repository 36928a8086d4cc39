#pragma once
// BetweenFactor<T>: e = local(z, between(x1, x2)) with between = x2 − x1 for vectors,
// R1ᵀ R2 for Rot3 and (R1ᵀ R2, R1ᵀ (t2 − t1)) for Pose3 (so z is x2 seen from x1).
// Rows in the block given (SensorBlock::kOther unless said otherwise).
#include <memory>

#include "imgiv/core/factor.h"
#include "imgiv/factors/manifold_jacobians.h"

namespace imgiv::factors {

template <class T>
class BetweenFactor : public Factor {
 public:
  using shared_ptr = std::shared_ptr<BetweenFactor>;
  BetweenFactor(Key key1, Key key2, const T& measured, NoiseModel::shared_ptr noise,
                SensorBlock block = SensorBlock::kOther, std::int64_t block_id = -1,
                RobustLoss::shared_ptr loss = nullptr)
      : Factor({key1, key2}, std::move(noise), block, block_id, std::move(loss)),
        measured_(measured) {}

  const T& measured() const { return measured_; }

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    using MJ = ManifoldJacobians<T>;
    typename MJ::Matrix H1, H2;
    const T rel = MJ::between(values.at<T>(keys()[0]), values.at<T>(keys()[1]),
                              H ? &H1 : nullptr, H ? &H2 : nullptr);
    const typename MJ::Tangent e = MJ::local(measured_, rel);
    if constexpr (MJ::N == 1) {
      // Scalar copies: GCC 12's -Warray-bounds misfires on Eigen's packet copy of a 1×1.
      error[0] = e[0];
      if (H) {
        const double Jl = MJ::localJacobianWrtSecond(measured_, rel)(0, 0);
        (*H)[0](0, 0) = Jl * H1(0, 0);
        (*H)[1](0, 0) = Jl * H2(0, 0);
      }
    } else {
      error = e;
      if (H) {
        const typename MJ::Matrix Jl = MJ::localJacobianWrtSecond(measured_, rel);
        (*H)[0] = Jl * H1;
        (*H)[1] = Jl * H2;
      }
    }
    return true;
  }

 private:
  T measured_;
};

}  // namespace imgiv::factors
