// The trajectory's analytic derivatives against central differences, the scenario's shape,
// and the IMU: noise-free samples integrated from the true initial state (a fourth-order
// Runge-Kutta strapdown written here) reproduce the trajectory; the noise has the ADIS16448
// statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "imgiv/sim/dataset_csv.h"
#include "imgiv/sim/gravity.h"
#include "imgiv/sim/imu_simulator.h"
#include "imgiv/sim/simulator.h"
#include "imgiv/sim/sports_field_trajectory.h"
#include "imgiv/sim/uniform_bspline.h"
#include "sim_test_support.h"

namespace imgiv::sim {
namespace {

SportsFieldTrajectory makeTrajectory(double duration) {
  SportsFieldMotion m;
  m.duration_s = duration;
  return SportsFieldTrajectory(SportsFieldGeometry{}, m, Eigen::Matrix3d::Identity(), 7);
}

// controlTime against the basis itself: a line through the control points at their times is
// reproduced exactly, and a single non-zero control point weighs most at its time (66/120).
TEST(UniformBSpline5, ControlPointsAreCentredAtTheirControlTime) {
  const double dt = 0.5;
  std::vector<double> line(20), spike(20, 0.0);
  for (int k = 0; k < 20; ++k) line[k] = 3.0 - 2.0 * UniformBSpline5::controlTime(k, dt);
  spike[9] = 1.0;
  const UniformBSpline5 f(dt, line), g(dt, spike);
  for (double t = 0.0; t < f.endTime(); t += 0.37) {
    EXPECT_NEAR(f.evaluate(t).v, 3.0 - 2.0 * t, 1e-12) << t;
    EXPECT_NEAR(f.evaluate(t).d, -2.0, 1e-12) << t;
  }
  const double t9 = UniformBSpline5::controlTime(9, dt);
  EXPECT_NEAR(g.evaluate(t9).v, 66.0 / 120.0, 1e-15);
  EXPECT_NEAR(g.evaluate(t9).d, 0.0, 1e-12);
  EXPECT_LT(g.evaluate(t9 - 0.1).v, g.evaluate(t9).v);
  EXPECT_LT(g.evaluate(t9 + 0.1).v, g.evaluate(t9).v);
}

TEST(SportsFieldTrajectory, AnalyticDerivativesMatchCentralDifferences) {
  const auto traj = makeTrajectory(200.0);
  const double h = 1e-4;
  for (double t : {12.3, 20.0, 47.77, 88.1, 133.0, 171.9}) {
    const TrajectoryState s = traj.evaluate(t), sp = traj.evaluate(t + h), sm = traj.evaluate(t - h);
    const Eigen::Vector3d v_num = (sp.p_w - sm.p_w) / (2 * h);
    const Eigen::Vector3d a_num = (sp.v_w - sm.v_w) / (2 * h);
    EXPECT_LT((v_num - s.v_w).norm(), 1e-6) << "t=" << t;
    EXPECT_LT((a_num - s.a_w).norm(), 1e-5) << "t=" << t;
    // Ṙ = R [ω]x  ->  [ω]x ≈ Rᵀ (R(t+h) - R(t-h)) / 2h
    const Eigen::Matrix3d W = s.R_wb.transpose() * (sp.R_wb - sm.R_wb) / (2 * h);
    const Eigen::Vector3d w_num(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
    EXPECT_LT((w_num - s.omega_b).norm(), 1e-6) << "t=" << t;
    EXPECT_NEAR((s.R_wb.transpose() * s.R_wb - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(SportsFieldTrajectory, StandsStillThenWalksTheTrack) {
  const auto traj = makeTrajectory(1500.0);
  const TrajectoryState s0 = traj.evaluate(0.0);
  for (double t = 0.0; t <= 10.0; t += 0.25) {
    const TrajectoryState s = traj.evaluate(t);
    EXPECT_LT((s.p_w - s0.p_w).norm(), 1e-12);
    EXPECT_LT(s.v_w.norm(), 1e-12);
    EXPECT_LT(s.omega_b.norm(), 1e-12);
  }
  // Walking: mean speed about 1.5 m/s, on the track (within a metre of the lane-1 line).
  const SportsFieldGeometry g;
  double speed_sum = 0;
  int n = 0;
  double max_off = 0;
  for (double t = 30.0; t < 1500.0; t += 0.5) {
    const TrajectoryState s = traj.evaluate(t);
    speed_sum += s.v_w.head<2>().norm();
    ++n;
    const double x = std::clamp(s.p_w.x(), -g.straight_length_m / 2, g.straight_length_m / 2);
    const double dist_to_centre_line = (s.p_w.head<2>() - Eigen::Vector2d(x, 0.0)).norm();
    max_off = std::max(max_off, std::abs(dist_to_centre_line - g.radius_m));
    EXPECT_NEAR(s.p_w.z(), 1.3, 0.05);
  }
  EXPECT_NEAR(speed_sum / n, 1.5, 0.1);
  EXPECT_LT(max_off, 1.0);
  EXPECT_NEAR(g.lapLength(), 400.0, 0.1);
  // 1500 s at 1.5 m/s: more than five laps.
  EXPECT_GT(traj.distanceWalked(1500.0), 5 * 400.0);
}

// Strapdown in w (non-rotating, constant gravity), fourth-order Runge-Kutta over each sample
// interval; ω and f at the interval's midpoint by four-point (cubic) interpolation of the samples.
struct NavState {
  Eigen::Vector3d p, v;
  Eigen::Quaterniond q;
};

NavState integrate(NavState x, const std::vector<ImuCsvRow>& imu, std::size_t k0, std::size_t k1, double g) {
  const Eigen::Vector3d g_w(0, 0, -g);
  auto deriv = [&](const NavState& s, const Eigen::Vector3d& w, const Eigen::Vector3d& f, Eigen::Vector3d* dp,
                   Eigen::Vector3d* dv, Eigen::Vector4d* dq) {
    *dp = s.v;
    *dv = s.q * f + g_w;
    const Eigen::Quaterniond wq(0, w.x(), w.y(), w.z());
    const Eigen::Quaterniond d = s.q * wq;
    *dq = 0.5 * d.coeffs();
  };
  auto add = [](const NavState& s, double h, const Eigen::Vector3d& dp, const Eigen::Vector3d& dv,
                const Eigen::Vector4d& dq) {
    NavState o;
    o.p = s.p + h * dp;
    o.v = s.v + h * dv;
    o.q.coeffs() = s.q.coeffs() + h * dq;
    return o;
  };
  for (std::size_t k = k0; k < k1; ++k) {
    const double h = (imu[k + 1].t_ns - imu[k].t_ns) * 1e-9;
    const Eigen::Vector3d w0 = imu[k].gyro, w1 = imu[k + 1].gyro;
    const Eigen::Vector3d f0 = imu[k].accel, f1 = imu[k + 1].accel;
    Eigen::Vector3d wm = 0.5 * (w0 + w1), fm = 0.5 * (f0 + f1);
    if (k > 0 && k + 2 < imu.size()) {  // (-x[k-1] + 9 x[k] + 9 x[k+1] - x[k+2]) / 16
      wm = (-imu[k - 1].gyro + 9 * w0 + 9 * w1 - imu[k + 2].gyro) / 16.0;
      fm = (-imu[k - 1].accel + 9 * f0 + 9 * f1 - imu[k + 2].accel) / 16.0;
    }
    Eigen::Vector3d p1, v1, p2, v2, p3, v3, p4, v4;
    Eigen::Vector4d q1, q2, q3, q4;
    deriv(x, w0, f0, &p1, &v1, &q1);
    deriv(add(x, h / 2, p1, v1, q1), wm, fm, &p2, &v2, &q2);
    deriv(add(x, h / 2, p2, v2, q2), wm, fm, &p3, &v3, &q3);
    deriv(add(x, h, p3, v3, q3), w1, f1, &p4, &v4, &q4);
    x.p += h / 6 * (p1 + 2 * p2 + 2 * p3 + p4);
    x.v += h / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
    x.q.coeffs() += h / 6 * (q1 + 2 * q2 + 2 * q3 + q4);
    x.q.normalize();
  }
  return x;
}

TEST(ImuSimulator, NoiseFreeSamplesIntegrateBackToTheTrajectoryFromTheFiles) {
  SimulationOptions o;
  o.duration_s = 60.0;
  o.simulate_camera = false;
  o.simulate_gnss = false;
  o.imu_noise = ImuNoiseModel::noiseFree();
  const SimulationResult r = runSimulation(o);
  const auto dir = testing::scratchDir("imu_integration");
  writeDataset(r, dir.string());
  const auto imu = readImuCsv((dir / "imu.csv").string());
  const auto gt = readGroundTruthCsv((dir / "groundtruth.csv").string());
  ASSERT_EQ(imu.size(), 12001u);
  ASSERT_EQ(gt.size(), imu.size());
  // From the true state at 0 s (standing), 20 s (just walking), 45 s: 10 s of integration each.
  for (double t_start : {0.0, 20.0, 45.0}) {
    const auto k0 = static_cast<std::size_t>(std::llround(t_start * 200));
    const std::size_t k1 = k0 + 2000;
    NavState x{gt[k0].p_w, gt[k0].v_w, gt[k0].q_wb};
    const NavState y = integrate(x, imu, k0, k1, r.gravity_mps2);
    EXPECT_LT((y.p - gt[k1].p_w).norm(), 1e-3) << "from " << t_start << " s";
    EXPECT_LT((y.v - gt[k1].v_w).norm(), 2e-4) << "from " << t_start << " s";
    // Attitude: the linear interpolation of ω between samples leaves a few µrad over 10 s.
    EXPECT_LT(y.q.angularDistance(gt[k1].q_wb), 1e-5) << "from " << t_start << " s";
    std::cout << "10 s of noise-free strapdown from " << t_start << " s: position error "
              << (y.p - gt[k1].p_w).norm() * 1e3 << " mm, attitude " << y.q.angularDistance(gt[k1].q_wb) * 1e6
              << " µrad\n";
  }
}

TEST(ImuSimulator, WhiteNoiseAndBiasRandomWalkHaveTheAdisStatistics) {
  // A standing IMU for 600 s: the measurement minus the truth (known biases removed) is white
  // with σ = density·√rate; the bias increments have σ = random walk·√dt.
  SportsFieldMotion m;
  m.duration_s = 600.0;
  m.standstill_s = 1e6;  // never walks
  const SportsFieldTrajectory traj(SportsFieldGeometry{}, m, Eigen::Matrix3d::Identity(), 3);
  const ImuNoiseModel noise;
  const double g = normalGravity(22.34 * std::numbers::pi / 180, 20.0);
  const ImuSimulation sim = simulateImu(traj, 200.0, g, noise, 0, 11);
  std::vector<std::vector<double>> gyro(3), acc(3), dbg(3), dba(3);
  for (std::size_t k = 0; k < sim.samples.size(); ++k) {
    const auto& s = sim.samples[k];
    const auto& t = sim.truth[k];
    const Eigen::Vector3d f_true = t.state.R_wb.transpose() * (t.state.a_w + Eigen::Vector3d(0, 0, g));
    for (int a = 0; a < 3; ++a) {
      gyro[a].push_back(s.gyro[a] - t.state.omega_b[a] - t.b_g[a]);
      acc[a].push_back(s.accel[a] - f_true[a] - t.b_a[a]);
      if (k > 0) {
        dbg[a].push_back(t.b_g[a] - sim.truth[k - 1].b_g[a]);
        dba[a].push_back(t.b_a[a] - sim.truth[k - 1].b_a[a]);
      }
    }
  }
  const double sg = noise.gyroscope_noise_density * std::sqrt(200.0);
  const double sa = noise.accelerometer_noise_density * std::sqrt(200.0);
  const double sbg = noise.gyroscope_random_walk * std::sqrt(1 / 200.0);
  const double sba = noise.accelerometer_random_walk * std::sqrt(1 / 200.0);
  for (int a = 0; a < 3; ++a) {
    const auto st_g = testing::seriesStats({gyro[a]}), st_a = testing::seriesStats({acc[a]});
    const auto st_bg = testing::seriesStats({dbg[a]}), st_ba = testing::seriesStats({dba[a]});
    EXPECT_NEAR(st_g.sigma / sg, 1.0, 0.02);
    EXPECT_NEAR(st_a.sigma / sa, 1.0, 0.02);
    EXPECT_NEAR(st_bg.sigma / sbg, 1.0, 0.02);
    EXPECT_NEAR(st_ba.sigma / sba, 1.0, 0.02);
    EXPECT_LT(std::abs(st_g.mean), 0.02 * sg);
    EXPECT_LT(std::abs(st_g.lag1), 0.02);
    EXPECT_LT(std::abs(st_a.lag1), 0.02);
  }
}

TEST(Gravity, SomiglianaAtTheEquatorPoleAndHongKong) {
  EXPECT_NEAR(normalGravity(0.0, 0.0), 9.7803253359, 1e-9);
  EXPECT_NEAR(normalGravity(std::numbers::pi / 2, 0.0), 9.8321849378, 1e-7);  // WGS-84 γ_p
  EXPECT_NEAR(normalGravity(22.34 * std::numbers::pi / 180, 0.0), 9.7878, 1e-3);
}

}  // namespace
}  // namespace imgiv::sim
