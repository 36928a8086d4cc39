// Pseudorange and Doppler factors: zero residual for a receiver/satellite configuration built
// here from first principles (own WGS-84 and ENU formulas, own Sagnac terms), Sagnac against
// an explicitly rotated Earth, Jacobians at random states in every key layout, geodesy.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "factor_testing.h"
#include "imgiv/core/geodesy.h"
#include "imgiv/core/key.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/pseudorange_factor.h"

using namespace imgiv;
using namespace imgiv::factors;
using namespace imgiv::symbol_shorthand;

namespace {

using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
constexpr double kC = 299792458.0;
constexpr double kOmega = 7.2921151467e-5;
constexpr double kPi = 3.14159265358979323846;

// --- the test's own geometry -------------------------------------------------------------
Eigen::Vector3d llhToEcef(double lat, double lon, double h) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double N = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  return {(N + h) * std::cos(lat) * std::cos(lon), (N + h) * std::cos(lat) * std::sin(lon),
          (N * (1 - e2) + h) * std::sin(lat)};
}
Eigen::Matrix3d enuToEcef(double lat, double lon) {
  const Eigen::Vector3d east(-std::sin(lon), std::cos(lon), 0.0);
  const Eigen::Vector3d up(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  const Eigen::Vector3d north = up.cross(east);
  Eigen::Matrix3d R;
  R.col(0) = east;
  R.col(1) = north;
  R.col(2) = up;
  return R;
}
Eigen::Matrix3d rotZ(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

struct Geometry {
  double lat = 30.52 * kPi / 180, lon = 114.36 * kPi / 180, h = 21.0;
  Eigen::Vector3d p_anc;
  Eigen::Matrix3d R_ne;
  double yaw = 0.37;
  Eigen::Vector3d p_w{35.0, -20.0, 3.0}, v_w{1.2, -0.5, 0.1};
  Vec4 clk{1234.5, -300.25, 87.0, 45000.0};
  double drift = 0.35;
  Eigen::Vector3d p_r, v_r;
  Geometry() {
    p_anc = llhToEcef(lat, lon, h);
    R_ne = enuToEcef(lat, lon);
    p_r = p_anc + R_ne * rotZ(yaw) * p_w;
    v_r = R_ne * rotZ(yaw) * v_w;
  }
  /// A satellite seen at (azimuth, elevation), 21,000 km away, moving at 3.9 km/s.
  SatelliteMeasurement satellite(int system, double az_deg, double el_deg) const {
    const double az = az_deg * kPi / 180, el = el_deg * kPi / 180;
    const Eigen::Vector3d los_enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    SatelliteMeasurement m;
    m.sat_id = system * 1000 + static_cast<int>(az_deg) % 37 + 1;
    m.system = system;
    m.sat_pos_ecef_m = p_r + 2.1e7 * (R_ne * los_enu);
    const Eigen::Vector3d tangent = m.sat_pos_ecef_m.cross(Eigen::Vector3d(0.3, -0.2, 1.0)).normalized();
    m.sat_vel_ecef_mps = 3900.0 * tangent;
    m.sat_clock_bias_m = 15021.7;
    m.sat_clock_drift_mps = 0.021;
    m.tgd_m = 1.2;
    m.iono_m = 3.4;
    m.tropo_m = 2.5;
    m.sigma_pseudorange_m = 3.0;
    m.sigma_range_rate_mps = 0.05;
    m.has_doppler = true;
    return m;
  }
  double sagnac(const Eigen::Vector3d& ps, const Eigen::Vector3d& pr) const {
    return kOmega / kC * (ps.x() * pr.y() - ps.y() * pr.x());
  }
  /// ρ of eq. (5) without noise or multipath, receiver antenna at pr.
  double pseudorange(const SatelliteMeasurement& m, const Eigen::Vector3d& pr) const {
    return (m.sat_pos_ecef_m - pr).norm() + sagnac(m.sat_pos_ecef_m, pr) + clk[m.system] -
           m.sat_clock_bias_m + m.tgd_m + m.iono_m + m.tropo_m;
  }
  /// Range rate, written out: line of sight, Sagnac rate, clock drifts.
  double rangeRate(const SatelliteMeasurement& m, const Eigen::Vector3d& pr, const Eigen::Vector3d& vr) const {
    const Eigen::Vector3d& ps = m.sat_pos_ecef_m;
    const Eigen::Vector3d& vs = m.sat_vel_ecef_mps;
    const Eigen::Vector3d u = (ps - pr).normalized();
    return u.dot(vs - vr) +
           kOmega / kC * (vs.x() * pr.y() + ps.x() * vr.y() - vs.y() * pr.x() - ps.y() * vr.x()) +
           drift - m.sat_clock_drift_mps;
  }
};

}  // namespace

TEST(Geodetic, RoundTripAndKnownPoints) {
  const Eigen::Vector3d eq = geodesy::geodeticToEcef({0.0, 0.0, 0.0});
  EXPECT_NEAR(eq.x(), 6378137.0, 1e-9);
  const Eigen::Vector3d pole = geodesy::geodeticToEcef({kPi / 2, 0.0, 0.0});
  EXPECT_NEAR(pole.z(), 6356752.314245, 1e-6);  // b of WGS-84
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double lat = 1.55 * U(rng), lon = kPi * U(rng), h = 5000.0 * U(rng) + 3000.0;
    const Eigen::Vector3d p = llhToEcef(lat, lon, h);
    const geodesy::Geodetic g = geodesy::ecefToGeodetic(p);
    EXPECT_NEAR(g.latitude_rad, lat, 1e-12);
    EXPECT_NEAR(g.longitude_rad, lon, 1e-12);
    EXPECT_NEAR(g.height_m, h, 1e-6);
    EXPECT_LT((geodesy::rotationEnuToEcef({lat, lon, h}) - enuToEcef(lat, lon)).norm(), 1e-14);
  }
}

TEST(PseudorangeFactor, ZeroResidualForAConsistentConfiguration) {
  const Geometry g;
  const EcefAnchor anchor(g.p_anc);
  Values x;
  x.insert(P(0), g.p_w);
  x.insert(C(0), g.clk);
  x.insert(Y(0), Vec1(g.yaw));
  // The same epoch as an interpolation at s = 0.3 between keyframes 1 and 2.
  const double s = 0.3;
  const Eigen::Vector3d p1 = g.p_w - s * Eigen::Vector3d(2.0, -1.0, 0.5);
  const Eigen::Vector3d p2 = p1 + Eigen::Vector3d(2.0, -1.0, 0.5);
  const Vec4 c1 = g.clk - s * Vec4(0.4, 0.4, 0.4, 0.4), c2 = c1 + Vec4(0.4, 0.4, 0.4, 0.4);
  x.insert(P(1), p1);
  x.insert(P(2), p2);
  x.insert(C(1), c1);
  x.insert(C(2), c2);
  int n = 0;
  for (int sys = 0; sys < 4; ++sys) {
    for (double az : {15.0, 110.0, 230.0, 300.0}) {
      SatelliteMeasurement m = g.satellite(sys, az + 7 * sys, 15.0 + (17 * n++) % 70);
      m.pseudorange_m = g.pseudorange(m, g.p_r);
      const PseudorangeFactor f(GnssStateKeys::single(P(0), C(0), Y(0)), m, anchor);
      Eigen::VectorXd e(1);
      ASSERT_TRUE(f.evaluateError(x, e, nullptr));
      EXPECT_LT(std::abs(e[0]), 1e-6) << "system " << sys << " az " << az;
      EXPECT_EQ(f.block(), SensorBlock::kGnss);
      EXPECT_EQ(f.blockId(), m.sat_id);
      EXPECT_EQ(f.noiseModel().sigmas()[0], 3.0);
      const PseudorangeFactor fi(GnssStateKeys::between(P(1), C(1), P(2), C(2), Y(0), s), m, anchor);
      ASSERT_TRUE(fi.evaluateError(x, e, nullptr));
      EXPECT_LT(std::abs(e[0]), 1e-6);
      // A 10 m error on the measurement shows as −10 m in e = h − z.
      m.pseudorange_m += 10.0;
      const PseudorangeFactor fb(GnssStateKeys::single(P(0), C(0), Y(0)), m, anchor);
      ASSERT_TRUE(fb.evaluateError(x, e, nullptr));
      EXPECT_NEAR(e[0], -10.0, 1e-6);
    }
  }
}

TEST(PseudorangeFactor, LeverArm) {
  const Geometry g;
  const EcefAnchor anchor(g.p_anc);
  const Eigen::Vector3d lever(0.3, -0.1, 0.8);
  const Rot3 R_wb = Rot3::Exp(Eigen::Vector3d(0.1, -0.2, 1.1));
  // The body is where the antenna minus the lever arm is.
  const Eigen::Vector3d p_body = g.p_w - R_wb.matrix() * lever;
  Values x;
  x.insert(P(0), p_body);
  x.insert(C(0), g.clk);
  x.insert(Y(0), Vec1(g.yaw));
  x.insert(Q(0), R_wb);
  GnssFactorOptions o;
  o.lever_arm_b = lever;
  GnssStateKeys k = GnssStateKeys::single(P(0), C(0), Y(0));
  k.q_i = Q(0);
  SatelliteMeasurement m = g.satellite(2, 70.0, 40.0);
  m.pseudorange_m = g.pseudorange(m, g.p_r);
  const PseudorangeFactor f(k, m, anchor, o);
  Eigen::VectorXd e(1);
  ASSERT_TRUE(f.evaluateError(x, e, nullptr));
  EXPECT_LT(std::abs(e[0]), 1e-6);
  EXPECT_EQ(f.keys().size(), 4u);
}

// The linear Sagnac term against the range to the satellite position rotated with the Earth
// during the signal's flight (light-time iteration): they agree to the second-order term
// (≈ 0.2 mm here).
TEST(PseudorangeFactor, SagnacMatchesTheRotatingEarth) {
  const Geometry g;
  for (double az : {60.0, 90.0, 250.0}) {  // not N/S: there the Sagnac term vanishes
    const SatelliteMeasurement m = g.satellite(0, az, 30.0);
    double tau = 0.07, range = 0.0;
    for (int it = 0; it < 10; ++it) {
      const Eigen::Vector3d ps_rx = rotZ(-kOmega * tau) * m.sat_pos_ecef_m;  // in receive-time axes
      range = (ps_rx - g.p_r).norm();
      tau = range / kC;
    }
    const double linear = (m.sat_pos_ecef_m - g.p_r).norm() + g.sagnac(m.sat_pos_ecef_m, g.p_r);
    EXPECT_NEAR(linear, range, 1e-3);
    EXPECT_GT(std::abs(g.sagnac(m.sat_pos_ecef_m, g.p_r)), 1.0);  // the term matters (≈ 10 m)
  }
}

TEST(DopplerFactor, ZeroResidualForAConsistentConfiguration) {
  const Geometry g;
  const EcefAnchor anchor(g.p_anc);
  Values x;
  x.insert(P(0), g.p_w);
  x.insert(V(0), g.v_w);
  x.insert(D(0), Vec1(g.drift));
  x.insert(Y(0), Vec1(g.yaw));
  GnssStateKeys k = GnssStateKeys::single(P(0), D(0), Y(0));
  k.v_i = V(0);
  for (double az : {20.0, 140.0, 260.0}) {
    SatelliteMeasurement m = g.satellite(1, az, 35.0);
    m.range_rate_mps = g.rangeRate(m, g.p_r, g.v_r);
    const DopplerFactor f(k, m, anchor);
    Eigen::VectorXd e(1);
    ASSERT_TRUE(f.evaluateError(x, e, nullptr));
    EXPECT_LT(std::abs(e[0]), 1e-6);
    EXPECT_EQ(f.block(), SensorBlock::kGnss);
    EXPECT_EQ(f.noiseModel().sigmas()[0], 0.05);

    // The same range rate as the time derivative of the pseudorange geometry (both ends
    // moving linearly), central difference over ±10 ms.
    const double h = 0.01;
    auto geometric = [&](double t) {
      const Eigen::Vector3d ps = m.sat_pos_ecef_m + t * m.sat_vel_ecef_mps;
      const Eigen::Vector3d pr = g.p_r + t * g.v_r;
      return (ps - pr).norm() + g.sagnac(ps, pr);
    };
    m.range_rate_mps = (geometric(h) - geometric(-h)) / (2 * h) + g.drift - m.sat_clock_drift_mps;
    const DopplerFactor fd(k, m, anchor);
    ASSERT_TRUE(fd.evaluateError(x, e, nullptr));
    EXPECT_LT(std::abs(e[0]), 1e-5);
    // Doppler sign: D [Hz] positive when approaching, ṙ = −λ D.
    EXPECT_DOUBLE_EQ(SatelliteMeasurement::rangeRateFromDoppler(1000.0, 0.19029367), -190.29367);
  }
}

namespace {
using imgiv::testing::randVec;
}  // namespace

// Every key layout: single epoch or interpolated, with or without a lever arm. Clocks of
// 100 m at most: the checker's step of 1e-6 on a value of 1e5 m would lose 5 digits.
TEST(GnssFactors, JacobiansAtRandomStates) {
  const Geometry g;
  const EcefAnchor anchor(g.p_anc);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int draw = 0; draw < 16; ++draw) {
    const bool interp = draw % 2 == 1, lever = (draw / 2) % 2 == 1;
    Values x;
    x.insert(P(0), randVec(rng, 100.0));
    x.insert(P(1), randVec(rng, 100.0));
    x.insert(V(0), randVec(rng, 10.0));
    x.insert(V(1), randVec(rng, 10.0));
    x.insert(C(0), Vec4(Vec4::Random() * 100.0));
    x.insert(C(1), Vec4(Vec4::Random() * 100.0));
    x.insert(D(0), Vec1(U(rng)));
    x.insert(D(1), Vec1(U(rng)));
    x.insert(Y(0), Vec1(6.0 * U(rng) - 3.0));
    x.insert(Q(0), Rot3::Exp(randVec(rng, 2.0)));
    x.insert(Q(1), Rot3::Exp(randVec(rng, 2.0)));
    GnssStateKeys kp = interp ? GnssStateKeys::between(P(0), C(0), P(1), C(1), Y(0), U(rng))
                              : GnssStateKeys::single(P(0), C(0), Y(0));
    GnssFactorOptions o;
    if (lever) {
      o.lever_arm_b = randVec(rng, 1.0);
      o.angular_rate_b = randVec(rng, 0.5);
      kp.q_i = Q(0);
      kp.q_j = Q(1);
    }
    SatelliteMeasurement m = g.satellite(draw % 4, 360.0 * U(rng), 10.0 + 70.0 * U(rng));
    // Residuals of tens of metres (a 45 km residual would cost the differences 9 digits).
    m.pseudorange_m = g.pseudorange(m, g.p_r) - g.clk[m.system] + 30.0 * U(rng);
    m.range_rate_mps = g.rangeRate(m, g.p_r, g.v_r) + U(rng);
    const PseudorangeFactor pr(kp, m, anchor, o);
    EXPECT_EQ(pr.keys().size(), static_cast<std::size_t>((interp ? 5 : 3) + (lever ? (interp ? 2 : 1) : 0)));
    EXPECT_CORRECT_FACTOR_JACOBIANS(pr, x, 1e-6) << "draw " << draw << " interp " << interp << " lever " << lever;

    GnssStateKeys kd = kp;
    kd.clk_i = D(0);
    kd.clk_j = D(1);
    kd.v_i = V(0);
    kd.v_j = V(1);
    const DopplerFactor dp(kd, m, anchor, o);
    EXPECT_CORRECT_FACTOR_JACOBIANS(dp, x, 1e-6);
  }
}

// Interpolated epoch with a lever arm: the orientation at the epoch from Eigen's quaternion
// slerp, the antenna from it; the factor interpolates on its own.
TEST(PseudorangeFactor, InterpolatedLeverArmMatchesSlerp) {
  const Geometry g;
  const EcefAnchor anchor(g.p_anc);
  const Eigen::Vector3d lever(0.4, 0.2, -0.9);
  const Eigen::Quaterniond q_i(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()));
  const Eigen::Quaterniond q_j(Eigen::AngleAxisd(1.1, Eigen::Vector3d(-0.1, 0.4, 1.0).normalized()));
  const double s = 0.35;
  const Eigen::Matrix3d R_s = q_i.slerp(s, q_j).toRotationMatrix();
  const Eigen::Vector3d p_body = g.p_w - R_s * lever;  // body at the epoch
  const Eigen::Vector3d step(1.5, 0.8, -0.2);           // p_j − p_i
  Values x;
  x.insert(P(0), Eigen::Vector3d(p_body - s * step));
  x.insert(P(1), Eigen::Vector3d(p_body + (1 - s) * step));
  x.insert(C(0), g.clk);
  x.insert(C(1), g.clk);
  x.insert(Y(0), Vec1(g.yaw));
  x.insert(Q(0), Rot3(q_i));
  x.insert(Q(1), Rot3(q_j));
  GnssStateKeys k = GnssStateKeys::between(P(0), C(0), P(1), C(1), Y(0), s);
  k.q_i = Q(0);
  k.q_j = Q(1);
  GnssFactorOptions o;
  o.lever_arm_b = lever;
  for (double az : {45.0, 160.0, 290.0}) {
    SatelliteMeasurement m = g.satellite(0, az, 50.0);
    m.pseudorange_m = g.pseudorange(m, g.p_r);
    const PseudorangeFactor f(k, m, anchor, o);
    Eigen::VectorXd e(1);
    ASSERT_TRUE(f.evaluateError(x, e, nullptr));
    EXPECT_LT(std::abs(e[0]), 1e-6);
  }
}

// Without the Sagnac term the caller gives the satellite in receive-time ECEF axes.
TEST(PseudorangeFactor, SagnacOffTakesRotatedSatellites) {
  const Geometry g;
  const EcefAnchor anchor(g.p_anc);
  Values x;
  x.insert(P(0), g.p_w);
  x.insert(C(0), g.clk);
  x.insert(Y(0), Vec1(g.yaw));
  GnssFactorOptions o;
  o.apply_sagnac = false;
  SatelliteMeasurement m = g.satellite(3, 100.0, 45.0);
  double tau = 0.07;
  Eigen::Vector3d ps_rx;
  for (int it = 0; it < 10; ++it) {
    ps_rx = rotZ(-kOmega * tau) * m.sat_pos_ecef_m;
    tau = (ps_rx - g.p_r).norm() / kC;
  }
  m.sat_pos_ecef_m = ps_rx;
  m.pseudorange_m = (ps_rx - g.p_r).norm() + g.clk[3] - m.sat_clock_bias_m + m.tgd_m + m.iono_m + m.tropo_m;
  const PseudorangeFactor f(GnssStateKeys::single(P(0), C(0), Y(0)), m, anchor, o);
  Eigen::VectorXd e(1);
  ASSERT_TRUE(f.evaluateError(x, e, nullptr));
  EXPECT_LT(std::abs(e[0]), 1e-6);
}
