#pragma once
// The receiver side of the GNSS factors: the w frame tied to ECEF by the anchor and the yaw
// offset ψ (eq. 6: p_e = R_n^e R_w^n(ψ) p_w + p_anc, R_w^n(ψ) = Rz(ψ)), the variables a GNSS
// factor reads, and the interpolation of the state between two keyframes.
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/key.h"
#include "imgiv/core/rot3.h"
#include "imgiv/core/geodesy.h"

namespace imgiv::factors {

/// The ECEF anchor (a constant after initialization) and R_n^e at its geodetic position.
class EcefAnchor {
 public:
  explicit EcefAnchor(const Eigen::Vector3d& p_anc_e);
  const Eigen::Vector3d& position() const { return p_anc_; }
  const Eigen::Matrix3d& rotationEnuToEcef() const { return R_ne_; }
  const geodesy::Geodetic& geodetic() const { return geo_; }
  /// R_n^e Rz(ψ) x_w: a w-frame vector in ECEF axes. H_x = R_n^e Rz(ψ), H_ψ = H_x (e_z × x_w).
  Eigen::Vector3d rotateToEcef(const Eigen::Vector3d& x_w, double yaw_rad,
                               Eigen::Matrix3d* H_x = nullptr, Eigen::Vector3d* H_yaw = nullptr) const;
  /// p_e = R_n^e Rz(ψ) p_w + p_anc.
  Eigen::Vector3d toEcef(const Eigen::Vector3d& p_w, double yaw_rad) const {
    return rotateToEcef(p_w, yaw_rad) + p_anc_;
  }

 private:
  Eigen::Vector3d p_anc_;
  Eigen::Matrix3d R_ne_;
  geodesy::Geodetic geo_;
};

/// The variables a GNSS factor reads. Without interpolation only the *_i keys are used; with
/// it, the epoch lies between keyframes i and j and x = (1 − s) x_i + s x_j for p, v and the
/// clocks, R = R_i Exp(s Log(R_iᵀ R_j)) for the orientation.
struct GnssStateKeys {
  Key p_i = 0;    // P(i), Vector3 [m] in w
  Key clk_i = 0;  // pseudorange: C(i), Vector4 [m]; Doppler: D(i), Vector1 [m/s]
  Key v_i = 0;    // Doppler only: V(i), Vector3 [m/s] in w
  Key q_i = 0;    // with a lever arm only: Q(i), Rot3 body→w
  Key yaw = 0;    // Y(0), Vector1 [rad]
  bool interpolate = false;
  double s = 0.0;  // (t − t_i) / (t_j − t_i) in [0, 1]
  Key p_j = 0, clk_j = 0, v_j = 0, q_j = 0;

  static GnssStateKeys single(Key p, Key clk, Key yaw) {
    GnssStateKeys k;
    k.p_i = p;
    k.clk_i = clk;
    k.yaw = yaw;
    return k;
  }
  static GnssStateKeys between(Key p_i, Key clk_i, Key p_j, Key clk_j, Key yaw, double s) {
    GnssStateKeys k = single(p_i, clk_i, yaw);
    k.interpolate = true;
    k.s = s;
    k.p_j = p_j;
    k.clk_j = clk_j;
    return k;
  }
};

/// Where each variable sits in a GNSS factor's keys (-1 when absent). Order:
/// P_i, [P_j], [V_i, [V_j]], CLK_i, [CLK_j], Y, [Q_i, [Q_j]].
struct GnssKeyLayout {
  int p_i = -1, p_j = -1, v_i = -1, v_j = -1, c_i = -1, c_j = -1, yaw = -1, q_i = -1, q_j = -1;

  /// The layout and, when keys_out is not null, the keys in that order.
  static GnssKeyLayout make(const GnssStateKeys& k, bool velocity, bool rotation,
                            std::vector<Key>* keys_out = nullptr);
};

/// R(s) = R_i Exp(s Log(R_iᵀ R_j)), with the Jacobians of its right perturbation with respect
/// to those of R_i and R_j.
Rot3 interpolateRotation(const Rot3& R_i, const Rot3& R_j, double s, Eigen::Matrix3d* H_i = nullptr,
                         Eigen::Matrix3d* H_j = nullptr);

}  // namespace imgiv::factors
