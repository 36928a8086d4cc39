// The native cost functions of the GNSS factors and of the factors the estimator's window has and
// the reference window lacks (native_cost_functions.h): the pseudorange, alone or with its
// multipath / atmosphere error states, the Doppler, the error states' Gauss-Markov links and
// stationary priors, the landmark's anchor observation and the marginalization prior. Each is the residual of the factor it
// replaces (the factor's header states it), whitened by the factor's noise model.
#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "imgiv/core/geodesy.h"
#include "imgiv/core/key.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/core/so3_jacobians.h"
#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/inverse_depth_factor.h"
#include "imgiv/factors/pseudorange_factor.h"
#include "native_cost_detail.h"

namespace imgiv::bench::native {

namespace {

// InverseDepthAnchorFactor, unit plane: e = (x_i, y_i) − ū_i for L = (x_i, y_i, λ).
class AnchorBearingCost final : public ceres::SizedCostFunction<2, 3> {
 public:
  explicit AnchorBearingCost(const factors::InverseDepthAnchorFactor& f)
      : uv_i_(f.uvAnchor()), W_(sqrtInformation<2>(f.noiseModel())) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> l(x[0]);
    if (!(l(2) > 0.0) || !l.allFinite()) return false;  // the domain of the landmark's other factors
    residual<2>(residuals) = W_ * (l.head<2>() - uv_i_);
    if (jacobians != nullptr && jacobians[0]) {
      Eigen::Matrix<double, 2, 3> J = Eigen::Matrix<double, 2, 3>::Zero();
      J.leftCols<2>() = W_;
      jacobian<2, 3>(jacobians[0]) = J;
    }
    return true;
  }

 private:
  Eigen::Vector2d uv_i_;
  Eigen::Matrix2d W_;
};

// The pseudorange of eq. (6) at a keyframe without lever arm, unwhitened, from the raw position,
// clock (4 systems) and yaw arrays: e and its Jacobians (none when de_dp is nullptr).
class PseudorangeGeometry {
 public:
  explicit PseudorangeGeometry(const factors::PseudorangeFactor& f)
      : anchor_(f.anchor()), ps_(f.measurement().sat_pos_ecef_m), system_(f.measurement().system) {
    const factors::SatelliteMeasurement& m = f.measurement();
    d0_ = ps_ - anchor_.position();
    d0_norm_ = d0_.norm();
    const Vec3& pa = anchor_.position();
    constant_m_ = (d0_norm_ - m.pseudorange_m) + kw_ * (ps_.x() * pa.y() - ps_.y() * pa.x()) - m.sat_clock_bias_m +
                  m.tgd_m + m.iono_m + m.tropo_m;
  }

  bool evaluate(const double* p, const double* clocks, const double* yaw, double* e, Eigen::RowVector3d* de_dp,
                double* de_dyaw) const {
    Mat3 M;
    Vec3 H_yaw;
    const Vec3 delta = anchor_.rotateToEcef(Eigen::Map<const Vec3>(p), yaw[0], &M, &H_yaw);  // p_r − p_anc
    const Vec3 d = d0_ - delta;
    const double r = d.norm();
    if (!(r > 0.0)) return false;
    // |d| − |d₀| without cancellation, as the factor evaluates it.
    const double dr = (delta.squaredNorm() - 2.0 * d0_.dot(delta)) / (r + d0_norm_);
    const double sagnac = kw_ * (ps_.x() * delta.y() - ps_.y() * delta.x());
    *e = constant_m_ + dr + sagnac + clocks[system_];
    if (de_dp == nullptr) return true;
    const Eigen::RowVector3d de_ddelta = -(d / r).transpose() + kw_ * Eigen::RowVector3d(-ps_.y(), ps_.x(), 0.0);
    *de_dp = de_ddelta * M;
    *de_dyaw = de_ddelta.dot(H_yaw);
    return true;
  }
  int system() const { return system_; }

 private:
  static constexpr double kw_ = geodesy::kEarthRotationRate / geodesy::kSpeedOfLight;  // Sagnac
  factors::EcefAnchor anchor_;
  Vec3 ps_, d0_;
  int system_;
  double d0_norm_ = 0, constant_m_ = 0;
};

// The fixed-size base of a pseudorange with N error states: keys P, C, Y, x_1 … x_N.
template <std::size_t... I>
auto pseudorangeBase(std::index_sequence<I...>) -> ceres::SizedCostFunction<1, 3, 4, 1, (static_cast<void>(I), 1)...>;
template <int N>
using PseudorangeBase = decltype(pseudorangeBase(std::make_index_sequence<N>()));

// A keyframe's PseudorangeFactor (N = 0: keys P, C, Y), or the CorrelatedPseudorangeFactor
// around one: e = e_pr(P, C, Y) + Σ s_i x_i, σ the white part (correlated_error_factors.h).
template <int N>
class PseudorangeCost final : public PseudorangeBase<N> {
 public:
  explicit PseudorangeCost(const factors::PseudorangeFactor& f)
      : geometry_(f), inv_sigma_(1.0 / f.measurement().sigma_pseudorange_m) {}
  explicit PseudorangeCost(const factors::CorrelatedPseudorangeFactor& f)
      : geometry_(f.pseudorange()), inv_sigma_(sqrtInformation<1>(f.noiseModel())(0, 0)) {
    for (int i = 0; i < N; ++i) scale_m_[i] = f.errorTerms()[static_cast<std::size_t>(i)].scale_m;
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::RowVector3d de_dp;
    double de_dyaw = 0;
    const bool with_jacobians = jacobians != nullptr;
    if (!geometry_.evaluate(x[0], x[1], x[2], residuals, with_jacobians ? &de_dp : nullptr, &de_dyaw)) return false;
    for (int i = 0; i < N; ++i) residuals[0] += scale_m_[i] * x[3 + i][0];
    residuals[0] *= inv_sigma_;
    if (!with_jacobians) return true;
    if (jacobians[0]) jacobian<1, 3>(jacobians[0]) = inv_sigma_ * de_dp;
    if (jacobians[1]) {
      JacMap<1, 4> J(jacobians[1]);
      J.setZero();
      J(0, geometry_.system()) = inv_sigma_;
    }
    if (jacobians[2]) jacobians[2][0] = inv_sigma_ * de_dyaw;
    for (int i = 0; i < N; ++i)
      if (jacobians[3 + i]) jacobians[3 + i][0] = inv_sigma_ * scale_m_[i];
    return true;
  }

 private:
  PseudorangeGeometry geometry_;
  double inv_sigma_;
  std::array<double, N> scale_m_{};
};

// DopplerFactor at a keyframe, no lever arm (doppler_factor.h): keys P, V, D, Y;
// e = uᵀ (v_s − v_r) + Ṡ + ḋt − c·δṫ_sat − ṙ̃, v_r = R_n^e Rz(ψ) v.
class DopplerCost final : public ceres::SizedCostFunction<1, 3, 3, 1, 1> {
 public:
  DopplerCost(const factors::DopplerFactor& f, const factors::EcefAnchor& anchor)
      : anchor_(anchor), ps_(f.measurement().sat_pos_ecef_m), vs_(f.measurement().sat_vel_ecef_mps),
        d0_(ps_ - anchor.position()),
        constant_mps_(-f.measurement().sat_clock_drift_mps - f.measurement().range_rate_mps),
        inv_sigma_(sqrtInformation<1>(f.noiseModel())(0, 0)) {}

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Mat3 M;
    Vec3 Hp_yaw, Hv_yaw;
    const Vec3 delta = anchor_.rotateToEcef(Eigen::Map<const Vec3>(x[0]), x[3][0], &M, &Hp_yaw);  // p_r − p_anc
    const Vec3 v_r = anchor_.rotateToEcef(Eigen::Map<const Vec3>(x[1]), x[3][0], nullptr, &Hv_yaw);
    const Vec3 p_r = anchor_.position() + delta;
    const Vec3 d = d0_ - delta;
    const double r = d.norm();
    if (!(r > 0.0)) return false;
    const Vec3 u = d / r, dv = vs_ - v_r;
    const double sagnac_rate = kw_ * (vs_.x() * p_r.y() + ps_.x() * v_r.y() - vs_.y() * p_r.x() - ps_.y() * v_r.x());
    residuals[0] = inv_sigma_ * (u.dot(dv) + sagnac_rate + constant_mps_ + x[2][0]);
    if (jacobians == nullptr) return true;
    // ∂u/∂δ = −(I − u uᵀ)/r; the Sagnac rate's ω/c (−v_sy, v_sx, 0) and (−y_s, x_s, 0).
    const Eigen::RowVector3d de_dpe =
        -(dv.transpose() * (Mat3::Identity() - u * u.transpose())) / r + kw_ * Eigen::RowVector3d(-vs_.y(), vs_.x(), 0.0);
    const Eigen::RowVector3d de_dve = -u.transpose() + kw_ * Eigen::RowVector3d(-ps_.y(), ps_.x(), 0.0);
    if (jacobians[0]) jacobian<1, 3>(jacobians[0]) = inv_sigma_ * de_dpe * M;
    if (jacobians[1]) jacobian<1, 3>(jacobians[1]) = inv_sigma_ * de_dve * M;
    if (jacobians[2]) jacobians[2][0] = inv_sigma_;
    if (jacobians[3]) jacobians[3][0] = inv_sigma_ * (de_dpe.dot(Hp_yaw) + de_dve.dot(Hv_yaw));
    return true;
  }

 private:
  static constexpr double kw_ = geodesy::kEarthRotationRate / geodesy::kSpeedOfLight;
  factors::EcefAnchor anchor_;
  Vec3 ps_, vs_, d0_;
  double constant_mps_, inv_sigma_;
};

// GaussMarkovFactor: e = x_j − φ x_i, φ recovered from the factor's Jacobian ∂e/∂x_i = −φ.
class GaussMarkovCost final : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  GaussMarkovCost(const Factor& f, const Values& initial) : w_(sqrtInformation<1>(f.noiseModel())(0, 0)) {
    Eigen::VectorXd e(1);
    std::vector<Eigen::MatrixXd> H{Eigen::MatrixXd(1, 1), Eigen::MatrixXd(1, 1)};
    f.evaluateError(initial, e, &H);
    phi_ = -H[0](0, 0);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    residuals[0] = w_ * (x[1][0] - phi_ * x[0][0]);
    if (jacobians != nullptr) {
      if (jacobians[0]) jacobians[0][0] = -w_ * phi_;
      if (jacobians[1]) jacobians[1][0] = w_;
    }
    return true;
  }

 private:
  double w_, phi_ = 0;
};

// StationaryPriorFactor: e = x, σ the stationary σ.
class StationaryPriorCost final : public ceres::SizedCostFunction<1, 1> {
 public:
  explicit StationaryPriorCost(const Factor& f) : w_(sqrtInformation<1>(f.noiseModel())(0, 0)) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    residuals[0] = w_ * x[0][0];
    if (jacobians != nullptr && jacobians[0]) jacobians[0][0] = w_;
    return true;
  }

 private:
  double w_;
};

Eigen::VectorXd vectorValue(const Values& values, Key k, int dim) {
  switch (dim) {
    case 1: return values.at<Vec<1>>(k);
    case 3: return values.at<Vec<3>>(k);
    case 4: return values.at<Vec<4>>(k);
    case 6: return values.at<Vec<6>>(k);
    default: throw std::invalid_argument("native marginalization prior: " + keyToString(k) + " is no stored vector");
  }
}

// LinearPriorFactor, the marginalization prior: e = r0 + R [x_1 ⊖ x̄_1; …], with first-estimate
// Jacobians (R constant in each block's right tangent, as the factor and VINS-Mono's
// MarginalizationFactor hold it). Its size is the marginalization's, so it is a
// ceres::CostFunction with the block sizes set at construction, as VINS-Mono writes it.
class MarginalPriorCost final : public ceres::CostFunction {
 public:
  MarginalPriorCost(const LinearPriorFactor& f, const std::map<Key, VariableKind>& kinds) : R_(f.R()), r0_(f.r0()) {
    set_num_residuals(static_cast<int>(r0_.size()));
    int col = 0;
    for (Key k : f.keys()) {
      const Values& points = f.linearizationPoints();
      Block b;
      b.rotation = kinds.at(k) == VariableKind::kRot3;
      b.col = col;
      b.dim = points.dim(k);
      if (b.rotation) {
        b.point_inverse = points.at<Rot3>(k).inverse();
      } else {
        b.point = vectorValue(points, k, b.dim);
      }
      mutable_parameter_block_sizes()->push_back(b.rotation ? 4 : b.dim);
      blocks_.push_back(std::move(b));
      col += blocks_.back().dim;
    }
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> e(residuals, r0_.size());
    e = r0_;
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      const Block& b = blocks_[i];
      if (b.rotation)
        e.noalias() += R_.middleCols<3>(b.col) * Rot3::Log(b.point_inverse * rotation(x[i]));
      else
        e.noalias() += R_.middleCols(b.col, b.dim) * (Eigen::Map<const Eigen::VectorXd>(x[i], b.dim) - b.point);
    }
    if (jacobians == nullptr) return true;
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      if (jacobians[i] == nullptr) continue;
      const Block& b = blocks_[i];
      Eigen::Map<RowMajor> J(jacobians[i], r0_.size(), b.rotation ? 4 : b.dim);
      if (b.rotation)
        J = R_.middleCols<3>(b.col) * rightTangentToQuaternion(x[i]);
      else
        J = R_.middleCols(b.col, b.dim);
    }
    return true;
  }

 private:
  struct Block {
    bool rotation = false;
    int col = 0, dim = 0;
    Eigen::VectorXd point;  // x̄ of a vector
    Rot3 point_inverse;     // x̄ᵀ of a rotation
  };
  Eigen::MatrixXd R_;
  Eigen::VectorXd r0_;
  std::vector<Block> blocks_;
};

template <int N>
ceres::CostFunction* correlated(const factors::CorrelatedPseudorangeFactor& f) {
  return new PseudorangeCost<N>(f);
}

// The Doppler's keys in the order DopplerCost reads them (P, V, D, Y), as the factor lays them out.
bool isKeyframeDoppler(const Factor& f) {
  const std::vector<Key>& k = f.keys();
  return k.size() == 4 && symbolChr(k[0]) == 'p' && symbolChr(k[1]) == 'v' && symbolChr(k[2]) == 'd' &&
         symbolChr(k[3]) == 'y';
}

}  // namespace

ceres::CostFunction* estimatorCostFunction(const Factor& f, const Values& initial, const NativeContext& context) {
  if (auto a = dynamic_cast<const factors::InverseDepthAnchorFactor*>(&f)) return new AnchorBearingCost(*a);
  if (auto pr = dynamic_cast<const factors::PseudorangeFactor*>(&f)) {
    if (f.keys().size() != 3) throw std::invalid_argument("native: pseudorange between keyframes or with lever arm");
    return new PseudorangeCost<0>(*pr);
  }
  if (auto c = dynamic_cast<const factors::CorrelatedPseudorangeFactor*>(&f)) {
    const std::size_t n = c->errorTerms().size();
    if (f.keys().size() != 3 + n) throw std::invalid_argument("native: error-state pseudorange between keyframes");
    switch (n) {
      case 1: return correlated<1>(*c);
      case 2: return correlated<2>(*c);
      case 3: return correlated<3>(*c);
      case 4: return correlated<4>(*c);
      default: throw std::invalid_argument("native: " + std::to_string(n) + " error states on a pseudorange");
    }
  }
  if (auto d = dynamic_cast<const factors::DopplerFactor*>(&f)) {
    if (!isKeyframeDoppler(f)) throw std::invalid_argument("native: Doppler between keyframes or with lever arm");
    if (!context.anchor) throw std::invalid_argument("native: a Doppler without the window's ECEF anchor");
    return new DopplerCost(*d, *context.anchor);
  }
  if (dynamic_cast<const factors::GaussMarkovFactor*>(&f)) return new GaussMarkovCost(f, initial);
  if (dynamic_cast<const factors::StationaryPriorFactor*>(&f)) return new StationaryPriorCost(f);
  if (auto m = dynamic_cast<const LinearPriorFactor*>(&f)) {
    if (!context.kinds) throw std::invalid_argument("native: a marginalization prior without the variables' kinds");
    return new MarginalPriorCost(*m, *context.kinds);
  }
  return nullptr;
}

}  // namespace imgiv::bench::native
