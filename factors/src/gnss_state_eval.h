#pragma once
// Private to the GNSS factors: the keys and the body state interpolated at the epoch.
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/values.h"
#include "imgiv/factors/gnss_receiver_model.h"

namespace imgiv::factors::detail {

inline std::vector<Key> gnssKeys(const GnssStateKeys& k, bool velocity, bool rotation) {
  std::vector<Key> keys;
  GnssKeyLayout::make(k, velocity, rotation, &keys);
  return keys;
}

/// The body position, velocity, orientation (with its Jacobians with respect to Q_i, Q_j)
/// interpolated at the epoch.
struct BodyState {
  double w_i = 1.0, w_j = 0.0;  // interpolation weights (1 − s, s)
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Rot3 R_wb;
  Eigen::Matrix3d H_Ri = Eigen::Matrix3d::Identity(), H_Rj = Eigen::Matrix3d::Zero();
};

inline BodyState bodyState(const Values& values, const std::vector<Key>& keys,
                           const GnssKeyLayout& L, double s) {
  BodyState b;
  const bool interp = L.p_j >= 0;
  b.w_i = interp ? 1.0 - s : 1.0;
  b.w_j = interp ? s : 0.0;
  b.p_w = b.w_i * values.at<Eigen::Vector3d>(keys[L.p_i]);
  if (interp) b.p_w += b.w_j * values.at<Eigen::Vector3d>(keys[L.p_j]);
  if (L.v_i >= 0) {
    b.v_w = b.w_i * values.at<Eigen::Vector3d>(keys[L.v_i]);
    if (interp) b.v_w += b.w_j * values.at<Eigen::Vector3d>(keys[L.v_j]);
  }
  if (L.q_i >= 0) {
    if (interp)
      b.R_wb = interpolateRotation(values.at<Rot3>(keys[L.q_i]), values.at<Rot3>(keys[L.q_j]), s,
                                   &b.H_Ri, &b.H_Rj);
    else
      b.R_wb = values.at<Rot3>(keys[L.q_i]);
  }
  return b;
}

}  // namespace imgiv::factors::detail
