#pragma once
// Test-only Pose3 factors for the optimizer suites: a prior and a relative-pose measurement,
// e = [Log(R_zᵀ R_iᵀ R_j); R_iᵀ (t_j − t_i) − t_z] on the (Rot3, Vector3) product manifold.
#include "imgiv/core/factor.h"
#include "imgiv/core/pose3.h"

namespace imgiv::testing {

class PosePriorFactor final : public Factor {
 public:
  PosePriorFactor(Key key, const Pose3& prior, NoiseModel::shared_ptr noise)
      : Factor({key}, std::move(noise), SensorBlock::kPrior), prior_(prior) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const Pose3& x = values.at<Pose3>(keys()[0]);
    Eigen::Matrix3d Jr_inv;
    const Eigen::Vector3d phi = Rot3::Log(prior_.rotation().between(x.rotation()), &Jr_inv);
    error.head<3>() = phi;
    error.tail<3>() = x.translation() - prior_.translation();
    if (H) {
      (*H)[0].setZero();
      (*H)[0].block<3, 3>(0, 0) = Jr_inv;
      (*H)[0].block<3, 3>(3, 3).setIdentity();
    }
    return true;
  }

 private:
  Pose3 prior_;
};

class PoseBetweenFactor final : public Factor {
 public:
  PoseBetweenFactor(Key i, Key j, const Pose3& measured, NoiseModel::shared_ptr noise)
      : Factor({i, j}, std::move(noise), SensorBlock::kOther), z_(measured) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    const Pose3& xi = values.at<Pose3>(keys()[0]);
    const Pose3& xj = values.at<Pose3>(keys()[1]);
    const Rot3 Rij = xi.rotation().between(xj.rotation());
    Eigen::Matrix3d Jr_inv, H_unrot;
    const Eigen::Vector3d phi = Rot3::Log(z_.rotation().between(Rij), &Jr_inv);
    const Eigen::Vector3d dt = xi.rotation().unrotate(xj.translation() - xi.translation(), &H_unrot);
    error.head<3>() = phi;
    error.tail<3>() = dt - z_.translation();
    if (H) {
      const Eigen::Matrix3d RiT = xi.rotation().matrix().transpose();
      (*H)[0].setZero();
      (*H)[0].block<3, 3>(0, 0) = -Jr_inv * Rij.matrix().transpose();
      (*H)[0].block<3, 3>(3, 0) = H_unrot;
      (*H)[0].block<3, 3>(3, 3) = -RiT;
      (*H)[1].setZero();
      (*H)[1].block<3, 3>(0, 0) = Jr_inv;
      (*H)[1].block<3, 3>(3, 3) = RiT;
    }
    return true;
  }

 private:
  Pose3 z_;
};

}  // namespace imgiv::testing
