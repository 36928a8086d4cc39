#include "imgiv/factors/imu_factor.h"

#include <stdexcept>
#include <string>

#include "imgiv/core/so3_jacobians.h"

namespace imgiv::factors {

namespace {
NoiseModel::shared_ptr imuNoise(const ImuPreintegration& pim) {
  // One mid-point step leaves δα and δβ driven by the same noise (a singular covariance).
  if (pim.samples().size() < 3 || !(pim.deltaT() > 0.0))
    throw std::invalid_argument("ImuFactor: the pre-integration holds " +
                                std::to_string(pim.samples().size()) +
                                " samples; at least 3 (two integration steps) are needed");
  try {
    return NoiseModel::Gaussian(pim.covariance());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("ImuFactor: pre-integration covariance over ") +
                                std::to_string(pim.deltaT()) + " s is not positive definite (" +
                                e.what() + ")");
  }
}
}  // namespace

ImuFactor::ImuFactor(Key p_i, Key q_i, Key v_i, Key b_i, Key p_j, Key q_j, Key v_j, Key b_j,
                     ImuPreintegration pim, std::int64_t interval_id, RobustLoss::shared_ptr loss)
    : Factor({p_i, q_i, v_i, b_i, p_j, q_j, v_j, b_j}, imuNoise(pim), SensorBlock::kImu,
             interval_id, std::move(loss)),
      pim_(std::move(pim)) {}

bool ImuFactor::reintegrateIfNeeded(const Vector6& bias_i) {
  if (!pim_.needsReintegration(bias_i)) return false;
  pim_.reintegrate(bias_i);
  markModified();  // linearizations at the old pre-integration are stale
  return true;
}

bool ImuFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                              std::vector<Eigen::MatrixXd>* H) const {
  const auto& k = keys();
  const Eigen::Vector3d& p_i = values.at<Eigen::Vector3d>(k[0]);
  const Rot3& R_i = values.at<Rot3>(k[1]);
  const Eigen::Vector3d& v_i = values.at<Eigen::Vector3d>(k[2]);
  const Vector6& b_i = values.at<Vector6>(k[3]);
  const Eigen::Vector3d& p_j = values.at<Eigen::Vector3d>(k[4]);
  const Rot3& R_j = values.at<Rot3>(k[5]);
  const Eigen::Vector3d& v_j = values.at<Eigen::Vector3d>(k[6]);
  const Vector6& b_j = values.at<Vector6>(k[7]);

  const double T = pim_.deltaT();
  const Eigen::Vector3d& g = pim_.params().gravity_w;
  const Vector6 db = b_i - pim_.biasHat();
  const Eigen::Vector3d dbg = db.tail<3>();
  const Eigen::Matrix3d J_tbg = pim_.dThetaDbg();
  Eigen::Matrix3d Jr_corr;
  const Rot3 dR_corr = pim_.deltaRotation() * Rot3::Exp(J_tbg * dbg, &Jr_corr);

  const Eigen::Matrix3d Rit = R_i.matrix().transpose();
  const Eigen::Vector3d dp_w = p_j - p_i - v_i * T - 0.5 * g * T * T;
  const Eigen::Vector3d dv_w = v_j - v_i - g * T;
  const Eigen::Vector3d dp_b = Rit * dp_w, dv_b = Rit * dv_w;
  const Rot3 E = dR_corr.inverse() * (R_i.inverse() * R_j);
  Eigen::Matrix3d Jr_inv;
  const Eigen::Vector3d r_theta = Rot3::Log(E, &Jr_inv);

  error.segment<3>(0) = dp_b - pim_.correctedAlpha(b_i);
  error.segment<3>(3) = dv_b - pim_.correctedBeta(b_i);
  error.segment<3>(6) = r_theta;
  error.segment<6>(9) = b_j - b_i;
  if (!H) return true;

  std::vector<Eigen::MatrixXd>& J = *H;
  for (auto& Jk : J) Jk.setZero();
  // P_i
  J[0].block<3, 3>(0, 0) = -Rit;
  // Q_i: ∂(Exp(δ)ᵀ Rᵢᵀ x)/∂δ = [Rᵢᵀ x]×; ∂r_θ = −Jr⁻¹ R_jᵀ R_i.
  J[1].block<3, 3>(0, 0) = skew(dp_b);
  J[1].block<3, 3>(3, 0) = skew(dv_b);
  J[1].block<3, 3>(6, 0) = -Jr_inv * R_j.matrix().transpose() * R_i.matrix();
  // V_i
  J[2].block<3, 3>(0, 0) = -Rit * T;
  J[2].block<3, 3>(3, 0) = -Rit;
  // B_i
  J[3].block<3, 3>(0, 0) = -pim_.dAlphaDba();
  J[3].block<3, 3>(0, 3) = -pim_.dAlphaDbg();
  J[3].block<3, 3>(3, 0) = -pim_.dBetaDba();
  J[3].block<3, 3>(3, 3) = -pim_.dBetaDbg();
  J[3].block<3, 3>(6, 3) = -Jr_inv * E.matrix().transpose() * Jr_corr * J_tbg;
  J[3].block<6, 6>(9, 0) = -Eigen::Matrix<double, 6, 6>::Identity();
  // P_j
  J[4].block<3, 3>(0, 0) = Rit;
  // Q_j
  J[5].block<3, 3>(6, 0) = Jr_inv;
  // V_j
  J[6].block<3, 3>(3, 0) = Rit;
  // B_j
  J[7].block<6, 6>(9, 0) = Eigen::Matrix<double, 6, 6>::Identity();
  return true;
}

}  // namespace imgiv::factors
