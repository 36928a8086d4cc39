#include "imgiv/core/noise_model.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace imgiv {

namespace {
void checkSigmas(const Eigen::VectorXd& sigmas, const char* who) {
  if (sigmas.size() == 0) throw std::invalid_argument(std::string(who) + ": dimension is zero");
  for (int i = 0; i < sigmas.size(); ++i)
    if (!(sigmas[i] > 0.0) || !std::isfinite(sigmas[i]))
      throw std::invalid_argument(std::string(who) + ": sigma[" + std::to_string(i) +
                                  "] = " + std::to_string(sigmas[i]) + " is not positive and finite");
}
}  // namespace

NoiseModel::shared_ptr NoiseModel::Isotropic(int dim, double sigma) {
  if (dim <= 0) throw std::invalid_argument("NoiseModel::Isotropic: dimension must be positive");
  return Diagonal(Eigen::VectorXd::Constant(dim, sigma));
}

NoiseModel::shared_ptr NoiseModel::Diagonal(const Eigen::VectorXd& sigmas) {
  checkSigmas(sigmas, "NoiseModel::Diagonal");
  auto model = std::shared_ptr<NoiseModel>(new NoiseModel());
  model->sigmas_ = sigmas;
  model->inv_sigmas_ = sigmas.cwiseInverse();
  model->isotropic_ = (model->inv_sigmas_.array() == model->inv_sigmas_[0]).all();
  return model;
}

NoiseModel::shared_ptr NoiseModel::Gaussian(const Eigen::MatrixXd& covariance) {
  if (covariance.rows() != covariance.cols() || covariance.rows() == 0)
    throw std::invalid_argument("NoiseModel::Gaussian: covariance must be square and non-empty");
  if (!covariance.allFinite())
    throw std::invalid_argument("NoiseModel::Gaussian: covariance has non-finite entries");
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * covariance.cwiseAbs().maxCoeff())
    throw std::invalid_argument("NoiseModel::Gaussian: covariance is not symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("NoiseModel::Gaussian: covariance is not positive definite");
  auto model = std::shared_ptr<NoiseModel>(new NoiseModel());
  model->sigmas_ = covariance.diagonal().cwiseSqrt();
  model->inv_sigmas_ = model->sigmas_.cwiseInverse();
  model->full_ = true;
  model->L_ = llt.matrixL();
  return model;
}

Eigen::MatrixXd NoiseModel::covariance() const {
  if (full_) return L_ * L_.transpose();
  return sigmas_.array().square().matrix().asDiagonal();
}

// By plain loops: the factors have 1-15 rows, where Eigen's set-up of a dynamic-size Ref
// expression (diagonal: ~200 instructions a call for a dozen products) and of its blocked
// triangular solve (full: ~5 k a call for the IMU factor's 15 × 3 blocks) cost more than the
// arithmetic. The estimator's linearization whitened ~4500 Jacobian blocks a pass.
namespace {
// x ← L⁻¹ x by forward substitution down the columns of L (column-major, n × n, lower).
inline void forwardSubstitute(const double* L, int n, double* x) {
  for (int k = 0; k < n; ++k) {
    const double* col = L + static_cast<std::ptrdiff_t>(k) * n;
    const double xk = x[k] / col[k];
    x[k] = xk;
    for (int i = k + 1; i < n; ++i) x[i] -= col[i] * xk;
  }
}
}  // namespace

void NoiseModel::whitenInPlace(Eigen::Ref<Eigen::VectorXd> v) const {
  checkRows(v.size(), "whitenInPlace");
  whitenColumns(v.data(), v.size(), 1, v.size());
}

void NoiseModel::checkRows(Eigen::Index rows, const char* who) const {
  if (rows != sigmas_.size())
    throw std::invalid_argument(std::string("NoiseModel::") + who + ": " + std::to_string(rows) +
                                " rows for a noise of dimension " + std::to_string(sigmas_.size()));
}

void NoiseModel::whitenColumns(double* x, Eigen::Index rows, Eigen::Index cols, Eigen::Index stride) const {
  if (full_) {
    for (Eigen::Index c = 0; c < cols; ++c) forwardSubstitute(L_.data(), static_cast<int>(rows), x + c * stride);
  } else if (isotropic_ && stride == rows) {
    // One scale of the whole contiguous block: the same products as row by row, vectorized.
    const double w = inv_sigmas_[0];
    for (Eigen::Index i = 0; i < rows * cols; ++i) x[i] *= w;
  } else {
    const double* w = inv_sigmas_.data();
    for (Eigen::Index c = 0; c < cols; ++c)
      for (Eigen::Index r = 0; r < rows; ++r) x[c * stride + r] *= w[r];
  }
}

void NoiseModel::whitenRowsInPlace(Eigen::Ref<Eigen::MatrixXd> H) const {
  checkRows(H.rows(), "whitenRowsInPlace");
  whitenColumns(H.data(), H.rows(), H.cols(), H.outerStride());
}

bool NoiseModel::whitenRowsOfFiniteBlocksInPlace(std::vector<Eigen::MatrixXd>& blocks) const {
  // One call for the whole Jacobian (a call per block, 2-6 entries for most factors, cost more
  // than its multiplications), with the finiteness test on the exponent bits (a loop the
  // compiler vectorizes).
  for (Eigen::MatrixXd& H : blocks) {
    checkRows(H.rows(), "whitenRowsOfFiniteBlocksInPlace");
    const double* x = H.data();
    std::uint64_t not_finite = 0;
    for (Eigen::Index i = 0; i < H.size(); ++i) {
      std::uint64_t bits;
      std::memcpy(&bits, x + i, sizeof bits);
      not_finite |= static_cast<std::uint64_t>((bits & 0x7ff0000000000000ull) == 0x7ff0000000000000ull);
    }
    if (not_finite) return false;
    whitenColumns(H.data(), H.rows(), H.cols(), H.rows());
  }
  return true;
}

}  // namespace imgiv
