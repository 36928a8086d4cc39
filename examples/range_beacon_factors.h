#pragma once
// The factors of the range-beacon example, written on core's Factor as an application writes
// its own: a planar vehicle state x = [p; v] (position in m, velocity in m/s, an
// Eigen::Vector4d variable), a constant-velocity motion model between consecutive states, a
// range to a beacon at a known position, and a prior on a state. Each implements
// evaluateError (the error and its Jacobians); whitening and linearization are the base's job.
#include <cstdint>

#include <Eigen/Core>

#include "imgiv/core/factor.h"

namespace imgiv::examples {

using PlanarState = Eigen::Vector4d;  // [p_x, p_y, v_x, v_y]

/// The discrete white-noise-acceleration model over dt (a continuous white acceleration of
/// spectral density q, m²/s³, on each axis): x_j = F x_i + w, w ~ N(0, Q), with
///   F = [I  dt·I; 0  I],   Q = q [dt³/3·I  dt²/2·I; dt²/2·I  dt·I]
/// (Bar-Shalom, Li & Kirubarajan, Estimation with Applications to Tracking and Navigation,
/// sec. 6.2.2). The simulation draws its truth from the same model.
struct ConstantVelocityModel {
  static Eigen::Matrix4d transition(double dt) {
    Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
    F.topRightCorner<2, 2>() = dt * Eigen::Matrix2d::Identity();
    return F;
  }
  static Eigen::Matrix4d processCovariance(double dt, double q) {
    Eigen::Matrix4d Q;
    const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
    Q << dt * dt * dt / 3.0 * I, dt * dt / 2.0 * I, dt * dt / 2.0 * I, dt * I;
    return q * Q;
  }
};

/// e = x_j − F x_i, with the process covariance Q as its noise: ∂e/∂x_i = −F, ∂e/∂x_j = I.
class ConstantVelocityFactor final : public Factor {
 public:
  ConstantVelocityFactor(Key i, Key j, double dt, double q, std::int64_t interval = -1)
      : Factor({i, j}, NoiseModel::Gaussian(ConstantVelocityModel::processCovariance(dt, q)), SensorBlock::kImu,
               interval),
        F_(ConstantVelocityModel::transition(dt)) {
    setRole(RowRole::kProcess);
  }

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const PlanarState& xi = values.at<PlanarState>(keys()[0]);
    const PlanarState& xj = values.at<PlanarState>(keys()[1]);
    error = xj - F_ * xi;
    if (H) {
      (*H)[0] = -F_;
      (*H)[1].setIdentity();
    }
    return true;
  }

 private:
  Eigen::Matrix4d F_;
};

/// The range from the vehicle's position p to a beacon at b: e = |p − b| − r, with
/// ∂e/∂x = [(p − b)ᵀ / |p − b|, 0, 0]. Undefined (false) at the beacon itself.
class RangeFactor final : public Factor {
 public:
  RangeFactor(Key x, const Eigen::Vector2d& beacon, double range_m, double sigma_m, std::int64_t beacon_id)
      : Factor({x}, NoiseModel::Isotropic(1, sigma_m), SensorBlock::kOther, beacon_id),
        beacon_(beacon),
        range_m_(range_m) {}

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const Eigen::Vector2d d = values.at<PlanarState>(keys()[0]).head<2>() - beacon_;
    const double distance = d.norm();
    if (!(distance > 1e-9)) return false;
    error[0] = distance - range_m_;
    if (H) {
      (*H)[0].setZero();
      (*H)[0].leftCols<2>() = d.transpose() / distance;
    }
    return true;
  }

  const Eigen::Vector2d& beacon() const { return beacon_; }

 private:
  Eigen::Vector2d beacon_;
  double range_m_;
};

/// e = x − x̄ with covariance P: what the application knows of a state (the initial one).
class StatePriorFactor final : public Factor {
 public:
  StatePriorFactor(Key x, const PlanarState& mean, const Eigen::Matrix4d& covariance)
      : Factor({x}, NoiseModel::Gaussian(covariance), SensorBlock::kPrior), mean_(mean) {}

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    error = values.at<PlanarState>(keys()[0]) - mean_;
    if (H) (*H)[0].setIdentity();
    return true;
  }

 private:
  PlanarState mean_;
};

}  // namespace imgiv::examples
