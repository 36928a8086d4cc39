#include "imgiv/core/noise_model.h"

#include <cmath>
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

void NoiseModel::whitenInPlace(Eigen::Ref<Eigen::VectorXd> v) const {
  if (full_)
    L_.triangularView<Eigen::Lower>().solveInPlace(v);
  else
    v.array() *= inv_sigmas_.array();
}

void NoiseModel::whitenRowsInPlace(Eigen::Ref<Eigen::MatrixXd> H) const {
  if (full_)
    L_.triangularView<Eigen::Lower>().solveInPlace(H);
  else
    H = inv_sigmas_.asDiagonal() * H;
}

}  // namespace imgiv
