#include "imgiv/core/factor.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace imgiv {

Factor::Factor(std::vector<Key> keys, NoiseModel::shared_ptr noise, SensorBlock block,
               std::int64_t block_id, RobustLoss::shared_ptr loss)
    : keys_(std::move(keys)),
      noise_(std::move(noise)),
      block_(block),
      block_id_(block_id),
      role_(block == SensorBlock::kPrior ? RowRole::kPrior : RowRole::kMeasurement),
      loss_(std::move(loss)) {
  if (!noise_) throw std::invalid_argument("Factor: a noise model is required");
  if (keys_.empty()) throw std::invalid_argument("Factor: a factor needs at least one key");
}

bool Factor::linearize(const Values& values, LinearizedFactor& out) const {
  const int m = dim();
  out.factor_revision = 0;  // the caller that records the stamps sets them again
  if (out.A.size() != keys_.size()) out.A.resize(keys_.size());
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const int n = values.dim(keys_[i]);
    if (out.A[i].rows() != m || out.A[i].cols() != n) out.A[i].resize(m, n);
  }
  if (out.b.size() != m) out.b.resize(m);
  // Each block's entries checked finite and whitened in the same pass.
  out.valid = evaluateError(values, out.b, &out.A) && out.b.allFinite() && noise_->whitenRowsOfFiniteBlocksInPlace(out.A);
  if (!out.valid) {
    out.robust_weight = 0.0;
    out.cost = 0.0;
    return false;
  }
  noise_->whitenInPlace(out.b);
  out.robust_weight = 1.0;
  const double s = out.b.squaredNorm();
  out.cost = 0.5 * (loss_ ? loss_->rho(s) : s);  // as error() computes it
  if (loss_) {
    // IRLS: scaling rows by √w makes the normal equations those of ρ's first-order model.
    out.robust_weight = loss_->weight(s);
    const double sqrt_w = std::sqrt(out.robust_weight);
    out.b *= sqrt_w;
    for (Eigen::MatrixXd& A : out.A) A *= sqrt_w;
  }
  return true;
}

Eigen::VectorXd Factor::whitenedError(const Values& values) const {
  Eigen::VectorXd e(dim());
  if (!evaluateError(values, e, nullptr) || !e.allFinite()) return Eigen::VectorXd();
  noise_->whitenInPlace(e);
  return e;
}

double Factor::error(const Values& values) const {
  // The cost is evaluated once per LM trial for every factor: keep the residual on the stack.
  constexpr int kStackRows = 64;
  const int m = dim();
  double s = 0.0;
  if (m <= kStackRows) {
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kStackRows, 1> e(m);
    if (!evaluateError(values, e, nullptr) || !e.allFinite()) return std::numeric_limits<double>::infinity();
    noise_->whitenInPlace(e);
    s = e.squaredNorm();
  } else {
    const Eigen::VectorXd e = whitenedError(values);
    if (e.size() == 0) return std::numeric_limits<double>::infinity();
    s = e.squaredNorm();
  }
  return 0.5 * (loss_ ? loss_->rho(s) : s);
}

}  // namespace imgiv
