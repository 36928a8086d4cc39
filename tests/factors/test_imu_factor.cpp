// IMU pre-integration and factor: integration against an independent mid-point integrator
// and an analytic trajectory, bias Jacobians against re-integration, covariance against a
// Monte Carlo, factor Jacobians against central differences; the influence of single samples
// against re-integration with a step from each sample on.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "factor_testing.h"
#include "imgiv/core/key.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/imu_preintegration.h"
#include "imgiv/factors/imu_sample_influence.h"
#include "imgiv/factors/running_preintegration.h"
#include "synthetic_trajectory.h"

using namespace imgiv;
using namespace imgiv::factors;
using imgiv::testing::SyntheticTrajectory;

namespace {

std::shared_ptr<ImuParams> euRoCParams() { return std::make_shared<ImuParams>(); }

// Larger noise than EuRoC's so that the cross-couplings (rotation error into velocity, bias
// walk into position) are a visible part of each variance; still the linear regime.
std::shared_ptr<ImuParams> largeNoiseParams() {
  auto params = euRoCParams();
  params->accel_noise_density = 0.02;
  params->gyro_noise_density = 0.005;
  params->accel_random_walk = 0.05;
  params->gyro_random_walk = 0.002;
  return params;
}

/// Ideal IMU samples along the synthetic trajectory on [t0, t0 + T] at `rate` Hz, plus a
/// constant bias [b_a; b_g].
std::vector<ImuSample> syntheticSamples(double t0, double T, double rate, const Vector6& bias,
                                        const Eigen::Vector3d& g_w) {
  SyntheticTrajectory traj;
  std::vector<ImuSample> out;
  const int n = static_cast<int>(std::lround(T * rate));
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + k / rate;
    out.push_back(ImuSample{t, traj.specificForce(t, g_w) + bias.head<3>(),
                            traj.at(t).omega_b + bias.tail<3>()});
  }
  return out;
}

ImuPreintegration preintegrate(const std::vector<ImuSample>& samples, const Vector6& bias_hat,
                               std::shared_ptr<const ImuParams> params = euRoCParams()) {
  ImuPreintegration pim(std::move(params), bias_hat);
  for (const ImuSample& s : samples) pim.addSample(s);
  return pim;
}

/// An independent, plain mid-point integrator (quaternions, no covariance).
struct PlainResult {
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero(), beta = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};
PlainResult plainMidpoint(const std::vector<ImuSample>& s, const Vector6& b) {
  PlainResult r;
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double dt = s[k].t_s - s[k - 1].t_s;
    const Eigen::Vector3d w = 0.5 * (s[k - 1].gyr + s[k].gyr) - b.tail<3>();
    const Eigen::Quaterniond q1 =
        (r.q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()))).normalized();
    const Eigen::Vector3d a =
        0.5 * (r.q * (s[k - 1].acc - b.head<3>()) + q1 * (s[k].acc - b.head<3>()));
    r.alpha += r.beta * dt + 0.5 * a * dt * dt;
    r.beta += a * dt;
    r.q = q1;
  }
  return r;
}

Vector6 testBias() {
  Vector6 b;
  b << 0.05, -0.08, 0.12, 0.01, -0.02, 0.015;
  return b;
}

}  // namespace

TEST(ImuPreintegration, MatchesAnIndependentMidpointIntegrator) {
  const Vector6 b = testBias();
  const auto samples = syntheticSamples(0.3, 1.0, 200.0, b, euRoCParams()->gravity_w);
  const ImuPreintegration pim = preintegrate(samples, b);
  const PlainResult plain = plainMidpoint(samples, b);
  EXPECT_NEAR(pim.deltaT(), 1.0, 1e-12);
  EXPECT_LT((pim.deltaAlpha() - plain.alpha).norm(), 1e-12);
  EXPECT_LT((pim.deltaBeta() - plain.beta).norm(), 1e-12);
  EXPECT_LT(pim.deltaRotation().quaternion().angularDistance(plain.q), 1e-12);
}

// The prediction converges to the analytic trajectory at second order in the sample interval.
TEST(ImuPreintegration, PredictsTheAnalyticTrajectory) {
  const Vector6 b = testBias();
  const auto params = euRoCParams();
  SyntheticTrajectory traj;
  const double t0 = 0.7, T = 1.0;
  const auto s0 = traj.at(t0), s1 = traj.at(t0 + T);
  double err_p[2], err_v[2], err_r[2];
  const double rates[2] = {200.0, 1000.0};
  for (int i = 0; i < 2; ++i) {
    const ImuPreintegration pim =
        preintegrate(syntheticSamples(t0, T, rates[i], b, params->gravity_w), b, params);
    Eigen::Vector3d p, v;
    Rot3 R;
    pim.predict(s0.p, Rot3(s0.R), s0.v, b, &p, &R, &v);
    err_p[i] = (p - s1.p).norm();
    err_v[i] = (v - s1.v).norm();
    err_r[i] = Rot3::Log(Rot3(s1.R).between(R)).norm();
  }
  std::cout << "analytic trajectory, 1 s at 200 / 1000 Hz: |dp| " << err_p[0] << " / " << err_p[1]
            << " m, |dv| " << err_v[0] << " / " << err_v[1] << " m/s, |dθ| " << err_r[0] << " / "
            << err_r[1] << " rad\n";
  EXPECT_LT(err_p[0], 1e-5);
  EXPECT_LT(err_v[0], 2e-5);
  EXPECT_LT(err_r[0], 5e-6);
  // Second order: 5× the rate, ≈ 25× smaller errors (accept ≥ 15×).
  EXPECT_GT(err_p[0] / err_p[1], 15.0);
  EXPECT_GT(err_v[0] / err_v[1], 15.0);
  EXPECT_GT(err_r[0] / err_r[1], 15.0);
}

// First-order bias Jacobians against central differences of full re-integrations.
TEST(ImuPreintegration, BiasJacobiansMatchReintegration) {
  const Vector6 b = testBias();
  const auto samples = syntheticSamples(0.1, 1.0, 200.0, b, euRoCParams()->gravity_w);
  const ImuPreintegration pim = preintegrate(samples, b);
  const double h = 1e-5;
  Eigen::Matrix<double, 9, 6> J_num;
  for (int c = 0; c < 6; ++c) {
    Vector6 bp = b, bm = b;
    bp[c] += h;
    bm[c] -= h;
    const ImuPreintegration p = preintegrate(samples, bp), m = preintegrate(samples, bm);
    J_num.block<3, 1>(0, c) = (p.deltaAlpha() - m.deltaAlpha()) / (2 * h);
    J_num.block<3, 1>(3, c) = (p.deltaBeta() - m.deltaBeta()) / (2 * h);
    J_num.block<3, 1>(6, c) =
        (Rot3::Log(pim.deltaRotation().between(p.deltaRotation())) -
         Rot3::Log(pim.deltaRotation().between(m.deltaRotation()))) / (2 * h);
  }
  Eigen::Matrix<double, 9, 6> J;
  J.setZero();
  J.block<3, 3>(0, 0) = pim.dAlphaDba();
  J.block<3, 3>(0, 3) = pim.dAlphaDbg();
  J.block<3, 3>(3, 0) = pim.dBetaDba();
  J.block<3, 3>(3, 3) = pim.dBetaDbg();
  J.block<3, 3>(6, 3) = pim.dThetaDbg();
  EXPECT_LT((J - J_num).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, J_num.cwiseAbs().maxCoeff()))
      << "analytic\n" << J << "\nnumerical\n" << J_num;
  // The first-order correction leaves a second-order error: halving the bias change
  // quarters it (accept a ratio above 3), and it is small for a realistic change.
  Vector6 db;
  db << 0.01, -0.02, 0.015, 1e-3, 2e-3, -1e-3;
  double err[2][3];
  for (int half = 0; half < 2; ++half) {
    const Vector6 b2 = b + (half ? 0.5 : 1.0) * db;
    const ImuPreintegration re = preintegrate(samples, b2);
    err[half][0] = (pim.correctedAlpha(b2) - re.deltaAlpha()).norm();
    err[half][1] = (pim.correctedBeta(b2) - re.deltaBeta()).norm();
    err[half][2] = Rot3::Log(pim.correctedRotation(b2).between(re.deltaRotation())).norm();
  }
  EXPECT_LT(err[0][0], 1e-4);
  EXPECT_LT(err[0][1], 1e-4);
  EXPECT_LT(err[0][2], 1e-5);
  for (int i = 0; i < 3; ++i) EXPECT_GT(err[0][i] / err[1][i], 3.0) << "component " << i;
}

// The influence of single samples (imu_sample_influence.h): their sum is the bias Jacobian, and
// a sensor step from any sample on moves the increments as re-integration with the step added
// to those samples does (uneven sample times, every axis, starts at the first, inside, the last).
TEST(ImuSampleInfluence, SumsToTheBiasJacobianAndAStepFromASampleMatchesReintegration) {
  const Vector6 b = testBias();
  auto samples = syntheticSamples(0.1, 0.45, 200.0, b, euRoCParams()->gravity_w);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-1.5e-3, 1.5e-3);
  for (std::size_t k = 1; k + 1 < samples.size(); ++k) samples[k].t_s += jitter(rng);
  const ImuPreintegration pim = preintegrate(samples, b);
  const std::vector<SampleInfluence> S = sampleInfluences(pim);
  ASSERT_EQ(S.size(), samples.size());
  SampleInfluence sum = SampleInfluence::Zero();
  for (const SampleInfluence& s : S) sum += s;
  const Eigen::Matrix<double, 9, 6> J = pim.jacobian().block<9, 6>(0, 9);
  EXPECT_LT((sum - J).cwiseAbs().maxCoeff(), 1e-12 * J.cwiseAbs().maxCoeff()) << sum << "\n\n" << J;

  const double h = 1e-5;
  auto stepped = [&](std::size_t m, int c, double v) {
    std::vector<ImuSample> s = samples;
    for (std::size_t k = m; k < s.size(); ++k) (c < 3 ? s[k].acc : s[k].gyr)[c % 3] += v;
    return preintegrate(s, b);
  };
  for (std::size_t m : {std::size_t{0}, std::size_t{1}, std::size_t{37}, samples.size() - 2, samples.size() - 1}) {
    SampleInfluence tail = SampleInfluence::Zero();
    for (std::size_t k = m; k < S.size(); ++k) tail += S[k];
    Eigen::Matrix<double, 9, 6> num;
    for (int c = 0; c < 6; ++c) {
      const ImuPreintegration p = stepped(m, c, h), q = stepped(m, c, -h);
      num.block<3, 1>(0, c) = (p.deltaAlpha() - q.deltaAlpha()) / (2 * h);
      num.block<3, 1>(3, c) = (p.deltaBeta() - q.deltaBeta()) / (2 * h);
      num.block<3, 1>(6, c) = (Rot3::Log(pim.deltaRotation().between(p.deltaRotation())) -
                               Rot3::Log(pim.deltaRotation().between(q.deltaRotation()))) / (2 * h);
    }
    // A step δ added to the samples reads as the linearization bias off by −δ.
    EXPECT_LT((tail + num).cwiseAbs().maxCoeff(), 1e-6 * std::max(1e-3, num.cwiseAbs().maxCoeff()))
        << "start sample " << m << "\nanalytic\n" << -tail << "\nnumerical\n" << num;
  }
}

TEST(ImuPreintegration, ReintegratesPastTheThreshold) {
  const Vector6 b = testBias();
  const auto samples = syntheticSamples(0.0, 0.5, 200.0, b, euRoCParams()->gravity_w);
  ImuPreintegration pim = preintegrate(samples, Vector6::Zero());
  Vector6 small = Vector6::Zero();
  small[0] = 0.05;  // below 0.1 m/s²
  small[4] = 0.005;  // below 0.01 rad/s
  EXPECT_FALSE(pim.needsReintegration(small));
  EXPECT_TRUE(pim.needsReintegration(b));  // |b_a| ≈ 0.15 > 0.1
  pim.reintegrate(b);
  const ImuPreintegration fresh = preintegrate(samples, b);
  EXPECT_EQ(pim.biasHat(), b);
  EXPECT_LT((pim.deltaAlpha() - fresh.deltaAlpha()).norm(), 1e-15);
  EXPECT_LT((pim.covariance() - fresh.covariance()).norm(), 1e-18);
  EXPECT_THROW(pim.addSample(samples.back()), std::invalid_argument);
}

// Covariance against a Monte Carlo of noisy integrations: per-sample white noise σ/√δt on
// every accelerometer and gyro sample, bias random walks σ√δt per step. 4000 runs make the
// standard error of a sample variance √(2/4000) ≈ 2.2 %, so 10 % is a 4.5σ bound.
TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  auto params = largeNoiseParams();
  const double rate = 200.0, dt = 1.0 / rate;
  const Vector6 b0 = testBias();
  const auto clean = syntheticSamples(0.2, 1.0, rate, b0, params->gravity_w);
  const ImuPreintegration pim = preintegrate(clean, b0, params);
  const PlainResult truth = plainMidpoint(clean, b0);  // noise free, true bias

  const int runs = 4000;
  std::mt19937 rng(20260314);
  std::normal_distribution<double> N(0.0, 1.0);
  auto randn3 = [&] { return Eigen::Vector3d(N(rng), N(rng), N(rng)); };
  const double sa = params->accel_noise_density / std::sqrt(dt);
  const double sg = params->gyro_noise_density / std::sqrt(dt);
  const double swa = params->accel_random_walk * std::sqrt(dt);
  const double swg = params->gyro_random_walk * std::sqrt(dt);
  Eigen::Matrix<double, 15, 1> sum = Eigen::Matrix<double, 15, 1>::Zero();
  Eigen::Matrix<double, 15, 15> sum2 = Eigen::Matrix<double, 15, 15>::Zero();
  std::vector<ImuSample> noisy(clean.size());
  for (int run = 0; run < runs; ++run) {
    Eigen::Vector3d ba = Eigen::Vector3d::Zero(), bg = Eigen::Vector3d::Zero();  // drift from b0
    for (std::size_t k = 0; k < clean.size(); ++k) {
      if (k > 0) {
        ba += swa * randn3();
        bg += swg * randn3();
      }
      noisy[k] = ImuSample{clean[k].t_s, clean[k].acc + ba + sa * randn3(),
                           clean[k].gyr + bg + sg * randn3()};
    }
    const PlainResult est = plainMidpoint(noisy, b0);  // integrated with the initial bias
    // δ = truth ⊖ estimate (the header's convention), biases: their drift over the window.
    Eigen::Matrix<double, 15, 1> d;
    d << truth.alpha - est.alpha, truth.beta - est.beta,
        Rot3::Log(Rot3(est.q).between(Rot3(truth.q))), ba, bg;
    sum += d;
    sum2 += d * d.transpose();
  }
  const Eigen::Matrix<double, 15, 1> mean = sum / runs;
  const Matrix15 cov_mc = (sum2 - runs * mean * mean.transpose()) / (runs - 1);
  double lo = 1e9, hi = 0.0;
  for (int i = 0; i < 15; ++i) {
    const double ratio = pim.covariance()(i, i) / cov_mc(i, i);
    EXPECT_NEAR(ratio, 1.0, 0.10) << "diagonal element " << i << ": propagated "
                                  << pim.covariance()(i, i) << ", Monte Carlo " << cov_mc(i, i);
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
  }
  std::cout << "propagated / Monte Carlo variance, 15 diagonal elements: " << lo << " .. " << hi
            << "\n";
}

namespace {
Eigen::Matrix3d skew3(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}
}  // namespace

// The block-by-block propagation of the covariance and the Jacobian against the dense 15 × 15
// recursion P ← F P Fᵀ + G Q Gᵀ, J ← F J written out from the mid-point model (header), with
// the rotations from quaternions and the right Jacobian J_r(φ) = I − (1 − cos θ)/θ² [φ]× +
// (θ − sin θ)/θ³ [φ]×², on an uneven sample spacing, with a bias.
TEST(ImuPreintegration, CovarianceAndJacobianMatchTheDenseRecursion) {
  auto params = largeNoiseParams();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Vector6 b_hat = testBias();
  std::vector<ImuSample> samples;
  double t = 0.3;
  for (int k = 0; k < 120; ++k) {
    samples.push_back(ImuSample{t, Eigen::Vector3d(0.4, -0.3, 9.81) + 2.0 * Eigen::Vector3d(U(rng), U(rng), U(rng)),
                                1.5 * Eigen::Vector3d(U(rng), U(rng), U(rng))});
    t += 0.004 + 0.003 * (0.5 + 0.5 * U(rng));
  }
  const ImuPreintegration pim = preintegrate(samples, b_hat, params);

  Matrix15 P = Matrix15::Zero(), J = Matrix15::Identity();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const double dt = samples[k].t_s - samples[k - 1].t_s;
    const Eigen::Vector3d phi = (0.5 * (samples[k - 1].gyr + samples[k].gyr) - b_hat.tail<3>()) * dt;
    const double th = phi.norm();
    const Eigen::Matrix3d K = skew3(phi);
    const Eigen::Matrix3d Jr = I - (1.0 - std::cos(th)) / (th * th) * K + (th - std::sin(th)) / (th * th * th) * K * K;
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(th, phi / th));
    const Eigen::Matrix3d R0 = q.toRotationMatrix(), R1 = (q * dq).toRotationMatrix();
    const Eigen::Matrix3d dRt = dq.toRotationMatrix().transpose();
    const Eigen::Vector3d a0 = samples[k - 1].acc - b_hat.head<3>(), a1 = samples[k].acc - b_hat.head<3>();
    const Eigen::Matrix3d A_th = -0.5 * (R0 * skew3(a0) + R1 * skew3(a1) * dRt);
    const Eigen::Matrix3d Rb = 0.5 * (R0 + R1);
    const Eigen::Matrix3d A_bg = 0.5 * R1 * skew3(a1) * Jr * dt;
    Matrix15 F = Matrix15::Identity();
    F.block<3, 3>(0, 3) = dt * I;
    F.block<3, 3>(0, 6) = 0.5 * dt * dt * A_th;
    F.block<3, 3>(0, 9) = -0.5 * dt * dt * Rb;
    F.block<3, 3>(0, 12) = 0.5 * dt * dt * A_bg;
    F.block<3, 3>(3, 6) = dt * A_th;
    F.block<3, 3>(3, 9) = -dt * Rb;
    F.block<3, 3>(3, 12) = dt * A_bg;
    F.block<3, 3>(6, 6) = dRt;
    F.block<3, 3>(6, 12) = -Jr * dt;
    Eigen::Matrix<double, 15, 12> G = Eigen::Matrix<double, 15, 12>::Zero();
    G.block<3, 3>(0, 0) = -0.5 * dt * dt * Rb;
    G.block<3, 3>(0, 3) = 0.5 * dt * dt * A_bg;
    G.block<3, 3>(3, 0) = -dt * Rb;
    G.block<3, 3>(3, 3) = dt * A_bg;
    G.block<3, 3>(6, 3) = -Jr * dt;
    G.block<3, 3>(9, 6) = I;
    G.block<3, 3>(12, 9) = I;
    Eigen::Matrix<double, 12, 1> qd;
    qd << Eigen::Vector3d::Constant(std::pow(params->accel_noise_density, 2) / dt),
        Eigen::Vector3d::Constant(std::pow(params->gyro_noise_density, 2) / dt),
        Eigen::Vector3d::Constant(std::pow(params->accel_random_walk, 2) * dt),
        Eigen::Vector3d::Constant(std::pow(params->gyro_random_walk, 2) * dt);
    P = (F * P * F.transpose() + G * qd.asDiagonal() * G.transpose()).eval();
    J = (F * J).eval();
    q = (q * dq).normalized();
  }
  const double dP = (pim.covariance() - P).cwiseAbs().maxCoeff(), dJ = (pim.jacobian() - J).cwiseAbs().maxCoeff();
  EXPECT_LE(dP, 1e-11 * P.cwiseAbs().maxCoeff()) << "covariance, max |difference| " << dP;
  EXPECT_LE(dJ, 1e-11 * J.cwiseAbs().maxCoeff()) << "Jacobian, max |difference| " << dJ;
  // Every block, not only the largest entries: relative to each block's own size.
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 5; ++c) {
      const double scale = std::max(P.block<3, 3>(3 * r, 3 * c).cwiseAbs().maxCoeff(), 1e-300);
      EXPECT_LE((pim.covariance().block<3, 3>(3 * r, 3 * c) - P.block<3, 3>(3 * r, 3 * c)).cwiseAbs().maxCoeff(),
                1e-9 * scale + 1e-300)
          << "covariance block (" << r << ", " << c << ")";
    }
}

namespace {
using imgiv::testing::randVec;
}  // namespace

TEST(ImuFactor, JacobiansAtRandomStates) {
  using namespace symbol_shorthand;
  std::mt19937 rng(7);
  const Vector6 b_hat = testBias();
  for (int draw = 0; draw < 6; ++draw) {
    const double T = draw < 3 ? 0.2 : 1.0;
    ImuPreintegration pim =
        preintegrate(syntheticSamples(0.1 * draw, T, 200.0, b_hat, euRoCParams()->gravity_w), b_hat);
    const ImuFactor f(P(0), Q(0), V(0), B(0), P(1), Q(1), V(1), B(1), pim, 0);
    Values x;
    x.insert(P(0), randVec(rng, 5.0));
    x.insert(Q(0), Rot3::Exp(randVec(rng, 1.5)));
    x.insert(V(0), randVec(rng, 2.0));
    Vector6 bi, bj;
    bi << b_hat.head<3>() + randVec(rng, 0.05), b_hat.tail<3>() + randVec(rng, 0.01);
    bj << randVec(rng, 0.1), randVec(rng, 0.02);
    x.insert(B(0), bi);
    x.insert(P(1), randVec(rng, 5.0));
    x.insert(Q(1), Rot3::Exp(randVec(rng, 1.5)));
    x.insert(V(1), randVec(rng, 2.0));
    x.insert(B(1), bj);
    EXPECT_CORRECT_FACTOR_JACOBIANS(f, x, 1e-6);
    EXPECT_EQ(f.dim(), 15);
    EXPECT_EQ(f.block(), SensorBlock::kImu);
  }
}

TEST(ImuFactor, ResidualVanishesOnTheTrajectory) {
  using namespace symbol_shorthand;
  const Vector6 b = testBias();
  const auto params = euRoCParams();
  const double t0 = 0.4, T = 0.5;
  ImuPreintegration pim = preintegrate(syntheticSamples(t0, T, 1000.0, b, params->gravity_w), b);
  ImuFactor f(P(3), Q(3), V(3), B(3), P(4), Q(4), V(4), B(4), pim, 3);
  SyntheticTrajectory traj;
  const auto s0 = traj.at(t0), s1 = traj.at(t0 + T);
  Values x;
  x.insert(P(3), s0.p);
  x.insert(Q(3), Rot3(s0.R));
  x.insert(V(3), s0.v);
  x.insert(B(3), b);
  x.insert(P(4), s1.p);
  x.insert(Q(4), Rot3(s1.R));
  x.insert(V(4), s1.v);
  x.insert(B(4), b);
  Eigen::VectorXd e(15);
  ASSERT_TRUE(f.evaluateError(x, e, nullptr));
  EXPECT_LT(e.head<3>().norm(), 1e-4);
  EXPECT_LT(e.segment<3>(3).norm(), 1e-4);
  EXPECT_LT(e.segment<3>(6).norm(), 1e-6);
  EXPECT_LT(e.tail<6>().norm(), 1e-15);
  EXPECT_EQ(f.blockId(), 3);
  // A bias estimate past the threshold triggers re-integration about it.
  Vector6 moved = b;
  moved[2] += 0.2;
  EXPECT_FALSE(f.reintegrateIfNeeded(b));
  EXPECT_TRUE(f.reintegrateIfNeeded(moved));
  EXPECT_EQ(f.preintegration().biasHat(), moved);
}

TEST(ImuFactor, ShortIntervals) {
  using namespace symbol_shorthand;
  const Vector6 b = testBias();
  const auto samples = syntheticSamples(0.0, 0.01, 200.0, b, euRoCParams()->gravity_w);  // 3 samples
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_NO_THROW(ImuFactor(P(0), Q(0), V(0), B(0), P(1), Q(1), V(1), B(1), preintegrate(samples, b), 0));
  const std::vector<ImuSample> two(samples.begin(), samples.begin() + 2);
  EXPECT_THROW(ImuFactor(P(0), Q(0), V(0), B(0), P(1), Q(1), V(1), B(1), preintegrate(two, b), 0),
               std::invalid_argument);
}

// A step longer than max_sample_interval_s (a dropout) against the closed form of one step in free
// fall without rotation (specific force and rate 0: ΔR = I, R̄ = I, J_r = I, and no coupling of the
// rate's noise into Δβ through a rotated specific force): the error of the specific force over the
// step is white noise σ_a²/δt plus the gap's constant σ_gap², so Δβ's variance is
// (σ_a²/δt + σ_gap²) δt², Δα's a quarter of that times δt², δθ's (σ_g²/δt + σ_gap,g²) δt²; a step
// at the threshold has the white noise alone.
TEST(ImuPreintegration, AGapsStepCarriesTheUnknownMotion) {
  const auto params = euRoCParams();
  const double sa = params->accel_noise_density, sg = params->gyro_noise_density;
  for (const double dt : {params->max_sample_interval_s, 2.0}) {
    ImuPreintegration pim(params, Vector6::Zero());
    pim.addSample(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    pim.addSample(dt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const bool gap = dt > params->max_sample_interval_s;
    const double qa = sa * sa / dt + (gap ? params->gap_accel_sigma * params->gap_accel_sigma : 0.0);
    const double qg = sg * sg / dt + (gap ? params->gap_gyro_sigma * params->gap_gyro_sigma : 0.0);
    const Matrix15& P = pim.covariance();
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(P(3 + i, 3 + i), qa * dt * dt, 1e-12 * qa * dt * dt) << "dt " << dt;
      EXPECT_NEAR(P(i, i), 0.25 * qa * dt * dt * dt * dt, 1e-12 * qa * dt * dt * dt * dt) << "dt " << dt;
      EXPECT_NEAR(P(i, 3 + i), 0.5 * qa * dt * dt * dt, 1e-12 * qa * dt * dt * dt) << "dt " << dt;
      EXPECT_NEAR(P(6 + i, 6 + i), qg * dt * dt, 1e-12 * qg * dt * dt) << "dt " << dt;
    }
  }
  // A 2 s gap: Δβ's σ is about gap_accel_sigma · 2 s, not the sensor's σ_a √(2 s).
  EXPECT_GT(params->gap_accel_sigma * 2.0, 1e3 * sa * std::sqrt(2.0));
}

// An interval that lies inside a gap of the stream (no sample between its ends) gets the sample
// interpolated at its middle as well: two gap steps, a covariance of full rank, and a factor;
// the three samples lie on the line between the samples that bound the gap.
TEST(ImuPreintegration, AnIntervalInsideAGapHasTwoStepsOnTheLineAcrossTheGap) {
  using namespace symbol_shorthand;
  const Vector6 b = testBias();
  const auto g = euRoCParams()->gravity_w;
  std::vector<ImuSample> stream = syntheticSamples(0.0, 1.0, 200.0, b, g);
  const std::vector<ImuSample> after = syntheticSamples(3.0, 1.0, 200.0, b, g);
  const ImuSample before_gap = stream.back(), after_gap = after.front();
  stream.insert(stream.end(), after.begin(), after.end());
  ImuPreintegration pim(euRoCParams(), b);
  pim.addSamplesBetween(stream, 1.5, 2.5);
  ASSERT_EQ(pim.samples().size(), 3u);
  const double span = after_gap.t_s - before_gap.t_s;
  for (const ImuSample& s : pim.samples()) {
    const double w = (s.t_s - before_gap.t_s) / span;
    EXPECT_LT((s.acc - ((1 - w) * before_gap.acc + w * after_gap.acc)).norm(), 1e-12) << s.t_s;
    EXPECT_LT((s.gyr - ((1 - w) * before_gap.gyr + w * after_gap.gyr)).norm(), 1e-12) << s.t_s;
  }
  EXPECT_NEAR(pim.samples()[1].t_s, 2.0, 1e-15);
  const Eigen::Matrix<double, 9, 9> increments = pim.covariance().topLeftCorner<9, 9>();
  EXPECT_EQ(increments.llt().info(), Eigen::Success);
  EXPECT_NO_THROW(ImuFactor(P(0), Q(0), V(0), B(0), P(1), Q(1), V(1), B(1), pim, 0));
  // The running pre-integration takes the same rule.
  RunningPreintegration running(euRoCParams(), b, 1.5);
  EXPECT_EQ(running.until(stream, 2.5).samples().size(), 3u);
}

// Windowing a stream: interpolated ends, interior samples, the same result as adding the
// samples of an exactly aligned grid by hand.
TEST(ImuPreintegration, AddsTheSamplesBetweenTwoTimes) {
  const Vector6 b = testBias();
  const auto g = euRoCParams()->gravity_w;
  const auto stream = syntheticSamples(0.0, 2.0, 200.0, b, g);
  // Aligned with the grid: identical to the plain samples of [0.5, 1.25].
  ImuPreintegration a(euRoCParams(), b);
  a.addSamplesBetween(stream, 0.5, 1.25);
  const ImuPreintegration ref = preintegrate(syntheticSamples(0.5, 0.75, 200.0, b, g), b);
  EXPECT_EQ(a.samples().size(), ref.samples().size());
  EXPECT_NEAR(a.deltaT(), 0.75, 1e-12);
  EXPECT_LT((a.deltaAlpha() - ref.deltaAlpha()).norm(), 1e-12);
  EXPECT_LT((a.covariance() - ref.covariance()).norm(), 1e-15);
  // Off the grid: ends interpolated.
  ImuPreintegration c(euRoCParams(), b);
  c.addSamplesBetween(stream, 0.5012, 1.2537);
  EXPECT_NEAR(c.samples().front().t_s, 0.5012, 1e-15);
  EXPECT_NEAR(c.samples().back().t_s, 1.2537, 1e-15);
  EXPECT_NEAR(c.deltaT(), 1.2537 - 0.5012, 1e-12);
  // To the very end of the stream, and the refusals.
  ImuPreintegration e(euRoCParams(), b);
  EXPECT_NO_THROW(e.addSamplesBetween(stream, 1.5, 2.0));
  ImuPreintegration f(euRoCParams(), b);
  EXPECT_THROW(f.addSamplesBetween(stream, 1.5, 2.1), std::invalid_argument);
  EXPECT_THROW(f.addSamplesBetween(stream, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(e.addSamplesBetween(stream, 0.2, 0.4), std::invalid_argument);  // not empty
}

// The running pre-integration of the epochs between keyframes: each call the same, bit for bit,
// as addSamplesBetween from scratch, for ends on the grid, 0.05 ms off a sample (where the
// sample gives way to the interpolated end), between samples, at the stream's last stamp and
// going back in time; the samples are those the rule of addSamplesBetween selects.
TEST(RunningPreintegration, EachEpochEqualsThePreintegrationFromScratch) {
  const Vector6 b = testBias();
  const auto stream = syntheticSamples(0.0, 2.0, 200.0, b, euRoCParams()->gravity_w);
  const double t_i = 0.5012;
  RunningPreintegration running(euRoCParams(), b, t_i);
  for (double t_j : {0.6, 0.60004, 0.7033, 0.7033, 0.75, 0.95 - 0.00005, 1.2, 1.0, 1.4999, 2.0}) {
    SCOPED_TRACE(t_j);
    ImuPreintegration scratch(euRoCParams(), b);
    scratch.addSamplesBetween(stream, t_i, t_j);
    const ImuPreintegration r = running.until(stream, t_j);
    ASSERT_EQ(r.samples().size(), scratch.samples().size());
    for (std::size_t k = 0; k < r.samples().size(); ++k) {
      EXPECT_EQ(r.samples()[k].t_s, scratch.samples()[k].t_s);
      EXPECT_EQ(r.samples()[k].acc, scratch.samples()[k].acc);
    }
    EXPECT_EQ(r.deltaT(), scratch.deltaT());
    EXPECT_EQ(r.deltaAlpha(), scratch.deltaAlpha());
    EXPECT_EQ(r.deltaBeta(), scratch.deltaBeta());
    EXPECT_EQ(r.deltaRotation().matrix(), scratch.deltaRotation().matrix());
    EXPECT_EQ(r.covariance(), scratch.covariance());
    EXPECT_EQ(r.jacobian(), scratch.jacobian());
    // The rule, written out: t_i, every stamp in (t_i + 0.1 ms, t_j − 0.1 ms), t_j.
    std::vector<double> times{t_i};
    for (const ImuSample& s : stream)
      if (s.t_s > t_i + 1e-4 && s.t_s < t_j - 1e-4) times.push_back(s.t_s);
    times.push_back(t_j);
    ASSERT_EQ(r.samples().size(), times.size());
    for (std::size_t k = 0; k < times.size(); ++k) EXPECT_EQ(r.samples()[k].t_s, times[k]);
  }
  // A stream that does not cover the end: refused, and the next call is as before.
  EXPECT_THROW(running.until(stream, 2.1), std::invalid_argument);
  EXPECT_THROW(running.until(stream, t_i), std::invalid_argument);
  ImuPreintegration scratch(euRoCParams(), b);
  scratch.addSamplesBetween(stream, t_i, 1.9);
  EXPECT_EQ(running.until(stream, 1.9).covariance(), scratch.covariance());
}
