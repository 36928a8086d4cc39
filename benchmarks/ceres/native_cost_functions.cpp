#include "native_cost_functions.h"

#include <stdexcept>

#include "native_cost_detail.h"

#include "imgiv/core/rot3.h"
#include "imgiv/core/so3_jacobians.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/prior_factor.h"

namespace imgiv::bench {

namespace {

using namespace native;

// ImuFactor, residual (2) of the paper: keys P_i Q_i V_i B_i P_j Q_j V_j B_j.
class ImuCost final : public ceres::SizedCostFunction<15, 3, 4, 3, 6, 3, 4, 3, 6> {
 public:
  explicit ImuCost(std::shared_ptr<const factors::ImuFactor> f)
      : f_(std::move(f)), W_(sqrtInformation<15>(f_->noiseModel())) {}

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const factors::ImuPreintegration& pim = f_->preintegration();
    const Eigen::Map<const Vec3> p_i(x[0]), v_i(x[2]), p_j(x[4]), v_j(x[6]);
    const Eigen::Map<const Vec<6>> b_i(x[3]), b_j(x[7]);
    const Rot3 R_i = rotation(x[1]), R_j = rotation(x[5]);
    const double T = pim.deltaT();
    const Vec3& g = pim.params().gravity_w;
    const Vec<6> b_i_value = b_i;
    const Mat3 J_tbg = pim.dThetaDbg();
    Mat3 Jr_corr;
    const Rot3 dR_corr = pim.deltaRotation() * Rot3::Exp(J_tbg * (b_i_value - pim.biasHat()).tail<3>(), &Jr_corr);
    const Mat3 Rit = R_i.matrix().transpose();
    const Vec3 dp_b = Rit * (p_j - p_i - v_i * T - 0.5 * g * T * T);
    const Vec3 dv_b = Rit * (v_j - v_i - g * T);
    const Rot3 E = dR_corr.inverse() * (R_i.inverse() * R_j);
    Mat3 Jr_inv;
    Vec<15> e;
    e.segment<3>(0) = dp_b - pim.correctedAlpha(b_i_value);
    e.segment<3>(3) = dv_b - pim.correctedBeta(b_i_value);
    e.segment<3>(6) = Rot3::Log(E, &Jr_inv);
    e.segment<6>(9) = b_j - b_i;
    residual<15>(residuals) = W_ * e;
    if (jacobians == nullptr) return true;
    using J15x3 = Eigen::Matrix<double, 15, 3>;
    if (jacobians[0]) jacobian<15, 3>(jacobians[0]) = W_.leftCols<3>() * -Rit;
    if (jacobians[1]) {
      J15x3 J = J15x3::Zero();
      J.block<3, 3>(0, 0) = skew(dp_b);
      J.block<3, 3>(3, 0) = skew(dv_b);
      J.block<3, 3>(6, 0) = -Jr_inv * R_j.matrix().transpose() * R_i.matrix();
      writeRotation<15>(W_, J, x[1], jacobians[1]);
    }
    if (jacobians[2]) jacobian<15, 3>(jacobians[2]) = W_.leftCols<3>() * (-Rit * T) - W_.middleCols<3>(3) * Rit;
    if (jacobians[3]) {
      Eigen::Matrix<double, 15, 6> J = Eigen::Matrix<double, 15, 6>::Zero();
      J.block<3, 3>(0, 0) = -pim.dAlphaDba();
      J.block<3, 3>(0, 3) = -pim.dAlphaDbg();
      J.block<3, 3>(3, 0) = -pim.dBetaDba();
      J.block<3, 3>(3, 3) = -pim.dBetaDbg();
      J.block<3, 3>(6, 3) = -Jr_inv * E.matrix().transpose() * Jr_corr * J_tbg;
      J.block<6, 6>(9, 0) = -Eigen::Matrix<double, 6, 6>::Identity();
      jacobian<15, 6>(jacobians[3]) = W_ * J;
    }
    if (jacobians[4]) jacobian<15, 3>(jacobians[4]) = W_.leftCols<3>() * Rit;
    if (jacobians[5]) {
      J15x3 J = J15x3::Zero();
      J.block<3, 3>(6, 0) = Jr_inv;
      writeRotation<15>(W_, J, x[5], jacobians[5]);
    }
    if (jacobians[6]) jacobian<15, 3>(jacobians[6]) = W_.middleCols<3>(3) * Rit;
    if (jacobians[7]) jacobian<15, 6>(jacobians[7]) = W_.rightCols<6>();
    return true;
  }

 private:
  std::shared_ptr<const factors::ImuFactor> f_;
  Eigen::Matrix<double, 15, 15> W_;
};

// InverseDepthFactor, eqs. (3)-(4), unit plane, fixed T_bc: keys P_i Q_i P_j Q_j L, the
// landmark λ (L = 1) or, with the anchor bearing estimated, (x_i, y_i, λ) (L = 3).
template <int L>
class InverseDepthCost final : public ceres::SizedCostFunction<2, 3, 4, 3, 4, L> {
 public:
  InverseDepthCost(const factors::InverseDepthFactor& f, const Pose3& T_bc)
      : uv_i_(f.uvAnchor()), uv_j_(f.uvObserved()), R_bc_(T_bc.rotation().matrix()), t_bc_(T_bc.translation()),
        W_(sqrtInformation<2>(f.noiseModel())) {}

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> p_i(x[0]), p_j(x[2]);
    const Mat3 R_i = rotation(x[1]).matrix(), R_j = rotation(x[3]).matrix();
    const double lambda = x[4][L - 1];
    const Vec3 u_i = L == 3 ? Vec3(x[4][0], x[4][1], 1.0) : Vec3(uv_i_.x(), uv_i_.y(), 1.0);
    if (!(lambda > 0.0) || !std::isfinite(lambda)) return false;
    // λ P_cj = R_bcᵀ (R_jᵀ w − λ t_bc), w = R_i (R_bc ū_i + λ t_bc) + λ (p_i − p_j).
    const Vec3 v = R_bc_ * u_i + lambda * t_bc_;
    const Vec3 w = R_i * v + lambda * (p_i - p_j);
    const Mat3 Rjt = R_j.transpose(), Rcb = R_bc_.transpose();
    const Vec3 wj = Rjt * w;
    const Vec3 f = Rcb * (wj - lambda * t_bc_);
    if (!(f.z() > kMinDepthM * lambda)) return false;
    const double iz = 1.0 / f.z();
    residual<2>(residuals) = W_ * Eigen::Vector2d(f.x() * iz - uv_j_.x(), f.y() * iz - uv_j_.y());
    if (jacobians == nullptr) return true;
    Eigen::Matrix<double, 2, 3> dpi;
    dpi << iz, 0.0, -f.x() * iz * iz, 0.0, iz, -f.y() * iz * iz;
    const Eigen::Matrix<double, 2, 3> Wdpi = W_ * dpi;
    const Mat3 A = Rcb * Rjt;  // ∂f/∂w
    const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
    if (jacobians[0]) jacobian<2, 3>(jacobians[0]) = Wdpi * (lambda * A);
    if (jacobians[1]) writeRotation<2>(I2, Wdpi * (-(A * R_i) * skew(v)), x[1], jacobians[1]);
    if (jacobians[2]) jacobian<2, 3>(jacobians[2]) = Wdpi * (-lambda * A);
    if (jacobians[3]) writeRotation<2>(I2, Wdpi * (Rcb * skew(wj)), x[3], jacobians[3]);
    if (jacobians[4]) {
      Eigen::Matrix<double, 2, L> J;
      J.col(L - 1) = Wdpi * (Rcb * (Rjt * (R_i * t_bc_ + p_i - p_j) - t_bc_));  // λ
      if constexpr (L == 3) J.template leftCols<2>() = Wdpi * (A * R_i * R_bc_.leftCols<2>());  // through R_bc ū_i
      jacobian<2, L>(jacobians[4]) = J;
    }
    return true;
  }

 private:
  static constexpr double kMinDepthM = 1e-3;  // InverseDepthFactor::Options' default
  Eigen::Vector2d uv_i_, uv_j_;
  Mat3 R_bc_;
  Vec3 t_bc_;
  Eigen::Matrix2d W_;
};

// ClockBiasFactor: e = c_j − c_i − d_i Δt 1₄; keys C_i C_j D_i.
class ClockBiasCost final : public ceres::SizedCostFunction<4, 4, 4, 1> {
 public:
  explicit ClockBiasCost(const factors::ClockBiasFactor& f) : dt_(f.dt()), W_(sqrtInformation<4>(f.noiseModel())) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Vec<4> e = Eigen::Map<const Vec<4>>(x[1]) - Eigen::Map<const Vec<4>>(x[0]) - Vec<4>::Constant(x[2][0] * dt_);
    residual<4>(residuals) = W_ * e;
    if (jacobians == nullptr) return true;
    if (jacobians[0]) jacobian<4, 4>(jacobians[0]) = -W_;
    if (jacobians[1]) jacobian<4, 4>(jacobians[1]) = W_;
    if (jacobians[2]) jacobian<4, 1>(jacobians[2]) = W_ * Vec<4>::Constant(-dt_);
    return true;
  }

 private:
  double dt_;
  Eigen::Matrix4d W_;
};

// ClockDriftFactor: e = d_j − d_i; keys D_i D_j.
class ClockDriftCost final : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  explicit ClockDriftCost(const factors::ClockDriftFactor& f) : w_(sqrtInformation<1>(f.noiseModel())(0, 0)) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    residuals[0] = w_ * (x[1][0] - x[0][0]);
    if (jacobians != nullptr) {
      if (jacobians[0]) jacobians[0][0] = -w_;
      if (jacobians[1]) jacobians[1][0] = w_;
    }
    return true;
  }

 private:
  double w_;
};

// PriorFactor of an N-vector: e = ±(x − x̄), an affine map e₀ + J (x − x₀) recovered from the
// factor at x₀ (its mean is private), exact for a linear residual.
template <int N>
class VectorPriorCost final : public ceres::SizedCostFunction<N, N> {
 public:
  VectorPriorCost(const Factor& f, const Vec<N>& x0) : x0_(x0), W_(sqrtInformation<N>(f.noiseModel())) {
    Eigen::VectorXd e(N);
    std::vector<Eigen::MatrixXd> H{Eigen::MatrixXd(N, N)};
    Values at;
    at.insert(f.keys()[0], x0);
    f.evaluateError(at, e, &H);
    e0_ = e;
    J_ = H[0];
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    residual<N>(residuals) = W_ * (e0_ + J_ * (Eigen::Map<const Vec<N>>(x[0]) - x0_));
    if (jacobians != nullptr && jacobians[0]) jacobian<N, N>(jacobians[0]) = W_ * J_;
    return true;
  }

 private:
  Vec<N> x0_, e0_;
  Eigen::Matrix<double, N, N> J_, W_;
};

// PriorFactor<Rot3>: e = Log(R̄ᵀ R), J = Jr⁻¹(e); R̄ = R₀ Exp(−e₀) from the factor at R₀.
class RotationPriorCost final : public ceres::SizedCostFunction<3, 4> {
 public:
  RotationPriorCost(const Factor& f, const Rot3& R0) : W_(sqrtInformation<3>(f.noiseModel())) {
    Eigen::VectorXd e(3);
    Values at;
    at.insert(f.keys()[0], R0);
    f.evaluateError(at, e, nullptr);
    prior_inverse_ = (R0 * Rot3::Exp(-Vec3(e))).inverse();
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Mat3 Jr_inv;
    residual<3>(residuals) = W_ * Rot3::Log(prior_inverse_ * rotation(x[0]), &Jr_inv);
    if (jacobians != nullptr && jacobians[0]) writeRotation<3>(W_, Jr_inv, x[0], jacobians[0]);
    return true;
  }

 private:
  Rot3 prior_inverse_;
  Mat3 W_;
};

template <int N>
ceres::CostFunction* vectorPrior(const Factor& f, const Values& initial) {
  return new VectorPriorCost<N>(f, initial.at<Vec<N>>(f.keys()[0]));
}

}  // namespace

Eigen::Matrix<double, 3, 4> rightTangentToQuaternion(const double* q) {
  // q ⊗ (v, 0) = (w v + q_v × v, −q_v·v); q' = q ⊗ (θ/2, 1) to first order, and Q_R has
  // orthonormal columns, so 2 Q_Rᵀ inverts ∂q/∂θ = Q_R / 2 on the tangent space.
  const Eigen::Map<const Vec3> qv(q);
  Eigen::Matrix<double, 4, 3> Q_R;
  Q_R.topRows<3>() = q[3] * Mat3::Identity() + skew(Vec3(qv));
  Q_R.row(3) = -qv.transpose();
  return 2.0 * Q_R.transpose();
}

ceres::CostFunction* makeNativeCostFunction(const Factor::shared_ptr& factor, const Values& initial,
                                            const NativeContext& context) {
  const Factor& f = *factor;
  if (auto imu = std::dynamic_pointer_cast<const factors::ImuFactor>(factor)) return new ImuCost(imu);
  if (auto vis = dynamic_cast<const factors::InverseDepthFactor*>(&f)) {
    if (vis->estimatesExtrinsic() || f.keys().size() != 5) throw std::invalid_argument("native: extrinsic not fixed");
    if (initial.dim(f.keys()[4]) == 3) return new InverseDepthCost<3>(*vis, context.T_bc);
    return new InverseDepthCost<1>(*vis, context.T_bc);
  }
  if (ceres::CostFunction* cost = native::estimatorCostFunction(f, initial, context)) return cost;
  if (auto cb = dynamic_cast<const factors::ClockBiasFactor*>(&f)) return new ClockBiasCost(*cb);
  if (auto cd = dynamic_cast<const factors::ClockDriftFactor*>(&f)) return new ClockDriftCost(*cd);
  if (dynamic_cast<const factors::PriorFactor<Rot3>*>(&f))
    return new RotationPriorCost(f, initial.at<Rot3>(f.keys()[0]));
  if (dynamic_cast<const factors::PriorFactor<Vec<1>>*>(&f)) return vectorPrior<1>(f, initial);
  if (dynamic_cast<const factors::PriorFactor<Vec<3>>*>(&f)) return vectorPrior<3>(f, initial);
  if (dynamic_cast<const factors::PriorFactor<Vec<4>>*>(&f)) return vectorPrior<4>(f, initial);
  if (dynamic_cast<const factors::PriorFactor<Vec<6>>*>(&f)) return vectorPrior<6>(f, initial);
  throw std::invalid_argument("makeNativeCostFunction: no native cost function for this factor type");
}

}  // namespace imgiv::bench
