#include "imgiv/factors/clock_factors.h"

#include <cmath>
#include <stdexcept>

namespace imgiv::factors {

ClockBiasFactor::ClockBiasFactor(Key c_i, Key c_j, Key d_i, double dt_s,
                                 NoiseModel::shared_ptr noise, std::int64_t block_id)
    : Factor({c_i, c_j, d_i}, std::move(noise), SensorBlock::kOther, block_id), dt_(dt_s) {
  setRole(RowRole::kProcess);
  if (dim() != 4) throw std::invalid_argument("ClockBiasFactor: the noise model must have 4 rows");
}

NoiseModel::shared_ptr ClockBiasFactor::noiseFromDensities(double q_b, double q_d, double dt) {
  return NoiseModel::Isotropic(4, std::sqrt(q_b * dt + q_d * dt * dt * dt / 3.0));
}

bool ClockBiasFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                                    std::vector<Eigen::MatrixXd>* H) const {
  const auto& k = keys();
  const Vector4& c_i = values.at<Vector4>(k[0]);
  const Vector4& c_j = values.at<Vector4>(k[1]);
  const double d_i = values.at<Vector1>(k[2])[0];
  error = c_j - c_i - Vector4::Constant(d_i * dt_);
  if (H) {
    (*H)[0] = -Eigen::Matrix4d::Identity();
    (*H)[1] = Eigen::Matrix4d::Identity();
    (*H)[2] = Vector4::Constant(-dt_);
  }
  return true;
}

ClockDriftFactor::ClockDriftFactor(Key d_i, Key d_j, NoiseModel::shared_ptr noise,
                                   std::int64_t block_id)
    : Factor({d_i, d_j}, std::move(noise), SensorBlock::kOther, block_id) {
  setRole(RowRole::kProcess);
  if (dim() != 1) throw std::invalid_argument("ClockDriftFactor: the noise model must have 1 row");
}

NoiseModel::shared_ptr ClockDriftFactor::noiseFromDensity(double q_d, double dt) {
  return NoiseModel::Isotropic(1, std::sqrt(q_d * dt));
}

bool ClockDriftFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                                     std::vector<Eigen::MatrixXd>* H) const {
  const auto& k = keys();
  error[0] = values.at<Vector1>(k[1])[0] - values.at<Vector1>(k[0])[0];
  if (H) {
    (*H)[0](0, 0) = -1.0;
    (*H)[1](0, 0) = 1.0;
  }
  return true;
}

InterSystemBiasPriorFactor::InterSystemBiasPriorFactor(Key c_k, std::vector<int> systems, int reference,
                                                       const Vector4& prior, double sigma_m)
    : Factor({c_k}, NoiseModel::Isotropic(static_cast<int>(systems.size()), sigma_m), SensorBlock::kPrior),
      systems_(std::move(systems)),
      reference_(reference),
      prior_(prior) {
  if (systems_.empty()) throw std::invalid_argument("InterSystemBiasPriorFactor: no system");
  if (reference_ < 0 || reference_ > 3)
    throw std::invalid_argument("InterSystemBiasPriorFactor: reference index outside G R E C");
  for (int s : systems_)
    if (s < 0 || s > 3 || s == reference_)
      throw std::invalid_argument("InterSystemBiasPriorFactor: system index outside G R E C or the reference");
}

bool InterSystemBiasPriorFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                                               std::vector<Eigen::MatrixXd>* H) const {
  const Vector4& c = values.at<Vector4>(keys()[0]);
  if (H) (*H)[0].setZero();
  for (std::size_t r = 0; r < systems_.size(); ++r) {
    const int s = systems_[r];
    const auto row = static_cast<Eigen::Index>(r);
    error[row] = (c[s] - c[reference_]) - (prior_[s] - prior_[reference_]);
    if (H) {
      (*H)[0](row, s) = 1.0;
      (*H)[0](row, reference_) = -1.0;
    }
  }
  return true;
}

}  // namespace imgiv::factors
