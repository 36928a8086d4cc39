#include "imgiv/factors/gnss_receiver_model.h"

#include <cstring>

#include "imgiv/core/so3_jacobians.h"

namespace imgiv::factors {

EcefAnchor::EcefAnchor(const Eigen::Vector3d& p_anc_e) : p_anc_(p_anc_e) {
  geo_ = geodesy::ecefToGeodetic(p_anc_e);
  R_ne_ = geodesy::rotationEnuToEcef(geo_);
}

namespace {
// R_n^e Rz(ψ) for the last anchor rotation and ψ this thread asked for. Every GNSS factor of a
// linearization reads the same two (each factor holds a copy of the anchor), and forming the
// product (Rz's sincos and quaternion, then 3 × 3 × 3) was 4 % of the estimator's keyframe.
// Matched bit for bit, so the memo returns exactly what it would compute; thread-local, so
// concurrent evaluations (Ceres' threads) do not share it.
struct AnchorYawRotation {
  double key[10];  // R_n^e (column-major), ψ
  Eigen::Matrix3d M;
  bool filled = false;
};
thread_local AnchorYawRotation last_rotation;

const Eigen::Matrix3d& anchorYawRotation(const Eigen::Matrix3d& R_ne, double yaw) {
  double key[10];
  std::memcpy(key, R_ne.data(), 9 * sizeof(double));
  key[9] = yaw;
  AnchorYawRotation& memo = last_rotation;
  if (!memo.filled || std::memcmp(key, memo.key, sizeof key) != 0) {
    std::memcpy(memo.key, key, sizeof key);
    memo.M = R_ne * Rot3::Rz(yaw).matrix();
    memo.filled = true;
  }
  return memo.M;
}
}  // namespace

Eigen::Vector3d EcefAnchor::rotateToEcef(const Eigen::Vector3d& x_w, double yaw,
                                         Eigen::Matrix3d* H_x, Eigen::Vector3d* H_yaw) const {
  const Eigen::Matrix3d& M = anchorYawRotation(R_ne_, yaw);
  if (H_x) *H_x = M;
  if (H_yaw) *H_yaw = M * Eigen::Vector3d(-x_w.y(), x_w.x(), 0.0);  // d Rz/dψ x = Rz (e_z × x)
  return M * x_w;
}

GnssKeyLayout GnssKeyLayout::make(const GnssStateKeys& k, bool velocity, bool rotation,
                                  std::vector<Key>* keys_out) {
  GnssKeyLayout L;
  int n = 0;
  auto add = [&](Key key) {
    if (keys_out) keys_out->push_back(key);
    return n++;
  };
  L.p_i = add(k.p_i);
  if (k.interpolate) L.p_j = add(k.p_j);
  if (velocity) {
    L.v_i = add(k.v_i);
    if (k.interpolate) L.v_j = add(k.v_j);
  }
  L.c_i = add(k.clk_i);
  if (k.interpolate) L.c_j = add(k.clk_j);
  L.yaw = add(k.yaw);
  if (rotation) {
    L.q_i = add(k.q_i);
    if (k.interpolate) L.q_j = add(k.q_j);
  }
  return L;
}

// φ = Log(R_iᵀR_j); R(s) = R_i Exp(sφ).
// Right perturbations: δR = Exp(sφ)ᵀ δ_i + s Jr(sφ) δφ, with δφ = Jr⁻¹(φ) δ_j − Jr⁻¹(φ) Exp(φ)ᵀ δ_i.
Rot3 interpolateRotation(const Rot3& R_i, const Rot3& R_j, double s, Eigen::Matrix3d* H_i,
                         Eigen::Matrix3d* H_j) {
  const Rot3 E = R_i.between(R_j);
  Eigen::Matrix3d Jr_inv;
  const Eigen::Vector3d phi = Rot3::Log(E, &Jr_inv);
  Eigen::Matrix3d Jr_s;
  const Rot3 Es = Rot3::Exp(s * phi, &Jr_s);
  if (H_i) *H_i = Es.matrix().transpose() - s * Jr_s * Jr_inv * E.matrix().transpose();
  if (H_j) *H_j = s * Jr_s * Jr_inv;
  return R_i * Es;
}

}  // namespace imgiv::factors
