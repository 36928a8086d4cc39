#include "imgiv/factors/inverse_depth_factor.h"

#include <cmath>
#include <stdexcept>

#include "imgiv/core/so3_jacobians.h"

namespace imgiv::factors {

namespace {
// ∂(u, v)/∂(x, y): the observation's own, or the pinhole diag(f_x, f_y).
Eigen::Matrix2d pixelJacobian(const InverseDepthFactor::Options& o) {
  if (o.pixel_jacobian) return *o.pixel_jacobian;
  return Eigen::Vector2d(o.fx, o.fy).asDiagonal();
}
}  // namespace

NoiseModel::shared_ptr InverseDepthFactor::noiseFor(const Options& o) {
  if (!(o.fx > 0.0) || !(o.fy > 0.0))
    throw std::invalid_argument("InverseDepthFactor: focal lengths must be positive");
  if (o.pixel_jacobian && !(o.pixel_jacobian->allFinite() && std::fabs(o.pixel_jacobian->determinant()) > 1e-12))
    throw std::invalid_argument("InverseDepthFactor: pixel_jacobian must be finite and invertible");
  if (o.units == Units::kPixels) return NoiseModel::Isotropic(2, o.sigma_px);
  if (!o.pixel_jacobian) return NoiseModel::Diagonal(Eigen::Vector2d(o.sigma_px / o.fx, o.sigma_px / o.fy));
  // e_px = J_π e: cov(e) = σ² J_π⁻¹ J_π⁻ᵀ = σ² (J_πᵀ J_π)⁻¹.
  const Eigen::Matrix2d Jinv = o.pixel_jacobian->inverse();
  Eigen::Matrix2d cov = o.sigma_px * o.sigma_px * Jinv * Jinv.transpose();
  cov = 0.5 * (cov + cov.transpose()).eval();
  return NoiseModel::Gaussian(cov);
}

InverseDepthFactor::InverseDepthFactor(Key p_i, Key q_i, Key p_j, Key q_j, Key lambda_l,
                                       const Eigen::Vector2d& uv_i, const Eigen::Vector2d& uv_j,
                                       const Pose3& T_bc, const Options& options,
                                       std::int64_t feature_id, RobustLoss::shared_ptr loss)
    : Factor({p_i, q_i, p_j, q_j, lambda_l}, noiseFor(options), SensorBlock::kVision,
             feature_id, std::move(loss)),
      uv_i_(uv_i), uv_j_(uv_j), T_bc_fixed_(T_bc), opt_(options) {}

InverseDepthFactor::InverseDepthFactor(Key p_i, Key q_i, Key p_j, Key q_j, Key lambda_l,
                                       Key T_bc_key, const Eigen::Vector2d& uv_i,
                                       const Eigen::Vector2d& uv_j, const Options& options,
                                       std::int64_t feature_id, RobustLoss::shared_ptr loss)
    : Factor({p_i, q_i, p_j, q_j, lambda_l, T_bc_key}, noiseFor(options),
             SensorBlock::kVision, feature_id, std::move(loss)),
      uv_i_(uv_i), uv_j_(uv_j), opt_(options) {}

bool InverseDepthFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                                       std::vector<Eigen::MatrixXd>* H) const {
  const auto& k = keys();
  const Eigen::Vector3d& p_i = values.at<Eigen::Vector3d>(k[0]);
  const Eigen::Matrix3d R_i = values.at<Rot3>(k[1]).matrix();
  const Eigen::Vector3d& p_j = values.at<Eigen::Vector3d>(k[2]);
  const Eigen::Matrix3d R_j = values.at<Rot3>(k[3]).matrix();
  Eigen::Vector3d u_i(uv_i_.x(), uv_i_.y(), 1.0);
  double lambda;
  if (opt_.anchor_bearing_state) {
    const Eigen::Vector3d& l = values.at<Eigen::Vector3d>(k[4]);
    u_i.head<2>() = l.head<2>();
    lambda = l(2);
  } else {
    lambda = values.at<Eigen::Matrix<double, 1, 1>>(k[4])[0];
  }
  const Pose3& T_bc = T_bc_fixed_ ? *T_bc_fixed_ : values.at<Pose3>(k[5]);
  const Eigen::Matrix3d R_bc = T_bc.rotation().matrix();
  const Eigen::Vector3d& t_bc = T_bc.translation();

  if (!(lambda > 0.0) || !std::isfinite(lambda)) return false;  // at infinity or behind c_i

  // λ P_cj = R_bcᵀ (R_jᵀ w − λ t_bc), w = λ (p_w − p_j) = R_i (R_bc ū_i + λ t_bc) + λ (p_i − p_j).
  const Eigen::Vector3d f_ci = R_bc * u_i;        // bearing in b_i
  const Eigen::Vector3d v = f_ci + lambda * t_bc;  // λ p_bi
  const Eigen::Vector3d w = R_i * v + lambda * (p_i - p_j);
  const Eigen::Matrix3d Rjt = R_j.transpose();
  const Eigen::Vector3d wj = Rjt * w;              // λ p_bj
  const Eigen::Matrix3d Rcb = R_bc.transpose();
  const Eigen::Vector3d f = Rcb * (wj - lambda * t_bc);  // λ P_cj
  // In front of c_j: P_cj,z = f_z / λ ≥ min depth.
  if (!(f.z() > opt_.min_depth_m * lambda)) return false;

  const double iz = 1.0 / f.z();
  Eigen::Vector2d e(f.x() * iz - uv_j_.x(), f.y() * iz - uv_j_.y());
  Eigen::Matrix<double, 2, 3> dpi;
  dpi << iz, 0.0, -f.x() * iz * iz, 0.0, iz, -f.y() * iz * iz;
  if (opt_.units == Units::kPixels) {
    const Eigen::Matrix2d Jp = pixelJacobian(opt_);
    e = Jp * e;
    dpi = Jp * dpi;
  }
  error = e;
  if (!H) return true;

  std::vector<Eigen::MatrixXd>& J = *H;
  const Eigen::Matrix3d A = Rcb * Rjt;  // ∂f/∂w
  J[0] = dpi * (lambda * A);                                  // P_i
  J[1] = dpi * (-(A * R_i) * skew(v));                        // Q_i: R_i Exp(δ) v
  J[2] = dpi * (-lambda * A);                                 // P_j
  J[3] = dpi * (Rcb * skew(wj));                              // Q_j: Exp(−δ) R_jᵀ w
  const Eigen::Vector3d df_dlambda = Rcb * (Rjt * (R_i * t_bc + p_i - p_j) - t_bc);
  if (opt_.anchor_bearing_state) {
    J[4].leftCols<2>() = dpi * (A * R_i * R_bc.leftCols<2>());  // (x_i, y_i): through f_ci = R_bc ū_i
    J[4].col(2) = dpi * df_dlambda;
  } else {
    J[4] = dpi * df_dlambda;  // λ
  }
  if (!T_bc_fixed_) {
    Eigen::Matrix<double, 3, 6> df;
    // R_bc Exp(δ): through R_bcᵀ, [f]× δ; through ū_i's bearing, −A R_i R_bc [ū_i]× δ.
    df.leftCols<3>() = skew(f) - A * R_i * R_bc * skew(u_i);
    df.rightCols<3>() = lambda * Rcb * (Rjt * R_i - Eigen::Matrix3d::Identity());
    J[5] = dpi * df;
  }
  return true;
}

InverseDepthAnchorFactor::InverseDepthAnchorFactor(Key landmark, const Eigen::Vector2d& uv_i,
                                                   const InverseDepthFactor::Options& options,
                                                   std::int64_t feature_id, RobustLoss::shared_ptr loss)
    : Factor({landmark}, InverseDepthFactor::noiseFor(options), SensorBlock::kVision, feature_id, std::move(loss)),
      uv_i_(uv_i),
      to_units_(options.units == InverseDepthFactor::Units::kPixels ? pixelJacobian(options)
                                                                     : Eigen::Matrix2d::Identity()) {}

bool InverseDepthAnchorFactor::evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                                             std::vector<Eigen::MatrixXd>* H) const {
  const Eigen::Vector3d& l = values.at<Eigen::Vector3d>(keys()[0]);
  if (!(l(2) > 0.0) || !l.allFinite()) return false;  // the same domain as the landmark's other factors
  error = to_units_ * (l.head<2>() - uv_i_);
  if (H) {
    (*H)[0].leftCols<2>() = to_units_;
    (*H)[0].col(2).setZero();
  }
  return true;
}

}  // namespace imgiv::factors
