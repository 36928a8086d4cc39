#include "imgiv/core/linear_prior_factor.h"

#include <algorithm>
#include <stdexcept>

namespace imgiv {

LinearPriorFactor::LinearPriorFactor(std::vector<Key> keys, const Values& linearization_points,
                                     Eigen::MatrixXd R, Eigen::VectorXd r0)
    : Factor(keys, NoiseModel::Isotropic(static_cast<int>(r0.size()), 1.0), SensorBlock::kPrior),
      R_(std::move(R)), r0_(std::move(r0)) {
  int offset = 0;
  for (Key k : keys) {
    if (!linearization_points.exists(k))
      throw std::invalid_argument("LinearPriorFactor: no linearization point for " + keyToString(k));
    offsets_.push_back(offset);
    offset += linearization_points.dim(k);
  }
  if (offset != R_.cols() || R_.rows() != r0_.size())
    throw std::invalid_argument("LinearPriorFactor: R and r0 do not match the keys' dimensions");
  // Keep only the linearization points of our keys (copying all of them and erasing the rest
  // was quadratic in the window's variables: 12 % of a marginalization with the GNSS error states).
  points_ = linearization_points.subset(this->keys());
  gram_.noalias() = R_.transpose() * R_;
}

bool LinearPriorFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                                      std::vector<Eigen::MatrixXd>* H) const {
  error = r0_;
  for (std::size_t i = 0; i < keys().size(); ++i) {
    const Key k = keys()[i];
    const int n = points_.dim(k);
    error.noalias() += R_.middleCols(offsets_[i], n) * points_.localCoordinates(k, values);
    if (H) (*H)[i] = R_.middleCols(offsets_[i], n);
  }
  return true;
}

}  // namespace imgiv
