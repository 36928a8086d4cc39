// ImuFactorBuilder: the continued pre-integration against one from scratch, a keyframe's
// predicted states against the closed form of a constant acceleration from rest, and the
// re-integration of the factors whose bias estimate moved against a pre-integration from
// scratch at the new bias.
#include <gtest/gtest.h>

#include <stdexcept>

#include "imgiv/core/fixed_lag_smoother.h"
#include "imgiv/core/rot3.h"
#include "imgiv/estimator/imu_factor_builder.h"
#include "imgiv/estimator/window_update.h"
#include "imgiv/factors/imu_factor.h"

namespace imgiv::estimator {
namespace {

using namespace imgiv::symbol_shorthand;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kG = 9.81;
const Eigen::Vector3d kAcc(0.2, -0.1, kG);  // specific force of a level body accelerating in x, −y

void feed(ImuFactorBuilder& builder, double t_end) {
  for (int n = 0; n * 0.005 <= t_end + 1e-12; ++n) {
    factors::ImuSample s;
    s.t_s = n * 0.005;
    s.acc = kAcc;
    builder.addSample(s);
  }
}

FixedLagSmootherParams tenKeyframes() {
  FixedLagSmootherParams params;
  params.lag_keyframes = 10;
  return params;
}

// A window of ten keyframes and an update holding keyframe 0 at rest at the origin, level,
// without bias.
struct RestingWindow {
  FixedLagSmoother smoother{tenKeyframes()};
  FactorKeyframes keyframe_of;
  WindowUpdate update{smoother, keyframe_of};
  RestingWindow() {
    update.insert(P(0), Eigen::Vector3d::Zero().eval(), 0.0);
    update.insert(Q(0), Rot3(), 0.0);
    update.insert(V(0), Eigen::Vector3d::Zero().eval(), 0.0);
    update.insert(B(0), Vector6::Zero().eval(), 0.0);
  }
};

TEST(ImuFactorBuilder, ContinuedPreintegrationEqualsOneFromScratchAndRestartsWithTheBias) {
  ImuFactorBuilder continued(factors::ImuParams::withGravity(kG)), fresh(factors::ImuParams::withGravity(kG));
  feed(continued, 2.0);
  feed(fresh, 2.0);
  Values values;
  values.insert(B(0), Vector6::Zero().eval());
  continued.preintegrate(0, 0.0, values, 0.5);
  const factors::ImuPreintegration a = continued.preintegrate(0, 0.0, values, 1.5);
  const factors::ImuPreintegration b = fresh.preintegrate(0, 0.0, values, 1.5);
  EXPECT_DOUBLE_EQ(a.deltaT(), 1.5);
  EXPECT_LT((a.deltaAlpha() - b.deltaAlpha()).norm(), 1e-12);
  EXPECT_LT((a.deltaBeta() - b.deltaBeta()).norm(), 1e-12);
  // Δβ of a constant specific force: a Δt (gravity is not in the pre-integration).
  EXPECT_LT((a.deltaBeta() - kAcc * 1.5).norm(), 1e-9);
  // A new bias estimate (a new revision of B(0)) starts the integration about it.
  Vector6 bias = Vector6::Zero();
  bias(0) = 0.05;
  values.update(B(0), bias);
  const factors::ImuPreintegration c = continued.preintegrate(0, 0.0, values, 1.5);
  EXPECT_LT((c.deltaBeta() - (kAcc - Eigen::Vector3d(0.05, 0.0, 0.0)) * 1.5).norm(), 1e-9);
  EXPECT_THROW(continued.preintegrate(0, 0.0, values, 2.5), std::invalid_argument);
}

TEST(ImuFactorBuilder, KeyframeStatesArePredictedFromTheLastOne) {
  ImuFactorBuilder builder(factors::ImuParams::withGravity(kG));
  feed(builder, 2.0);
  RestingWindow window;
  WindowUpdate& update = window.update;
  Values bias;
  bias.insert(B(0), Vector6::Zero().eval());
  const double T = 2.0;
  builder.addKeyframe(0, 1, T, builder.preintegrate(0, 0.0, bias, T), update);
  // From rest, level, with gravity cancelled by the vertical specific force:
  // p = ½ a T², v = a T for a = (0.2, −0.1, 0).
  const Eigen::Vector3d a(0.2, -0.1, 0.0);
  EXPECT_LT((update.at<Eigen::Vector3d>(P(1)) - 0.5 * a * T * T).norm(), 1e-9);
  EXPECT_LT((update.at<Eigen::Vector3d>(V(1)) - a * T).norm(), 1e-9);
  EXPECT_LT(Rot3::Log(update.at<Rot3>(Q(1))).norm(), 1e-12);
  EXPECT_EQ(update.at<Vector6>(B(1)), Vector6::Zero());
}

// A rotating, accelerating body, so that a gyro bias change moves Δα, Δβ and ΔR.
std::vector<factors::ImuSample> turningSamples(double t_end) {
  std::vector<factors::ImuSample> stream;
  for (int n = 0; n * 0.005 <= t_end + 1e-12; ++n) {
    const double t = n * 0.005;
    stream.push_back({t, Eigen::Vector3d(0.3 * std::sin(t), -0.2, kG + 0.1 * t), Eigen::Vector3d(0.1, -0.05, 0.2)});
  }
  return stream;
}

const factors::ImuFactor& imuFactorFrom(const FactorGraph& graph, Key b_i) {
  for (const auto& f : graph.slots())
    if (auto* imu = dynamic_cast<const factors::ImuFactor*>(f.get()); imu && imu->keys()[3] == b_i) return *imu;
  throw std::logic_error("no ImuFactor from that bias");
}

TEST(ImuFactorBuilder, ReintegratesTheFactorsWhoseBiasMovedPastTheThreshold) {
  const factors::ImuParams params = factors::ImuParams::withGravity(kG);  // thresholds 0.1 m/s², 0.01 rad/s
  ImuFactorBuilder builder(params);
  const std::vector<factors::ImuSample> stream = turningSamples(2.0);
  for (const auto& s : stream) builder.addSample(s);
  RestingWindow window;
  WindowUpdate& update = window.update;
  Values zero_bias;
  zero_bias.insert(B(0), Vector6::Zero().eval());
  zero_bias.insert(B(1), Vector6::Zero().eval());
  builder.addKeyframe(0, 1, 1.0, builder.preintegrate(0, 0.0, zero_bias, 1.0), update);
  builder.addKeyframe(1, 2, 2.0, builder.preintegrate(1, 1.0, zero_bias, 2.0), update);
  update.apply(false);

  // B(0) past the gyro threshold (0.02 > 0.01 rad/s), B(1) within both (0.05 m/s², 0.005 rad/s).
  Vector6 moved, within;
  moved << 0.0, 0.0, 0.0, 0.02, 0.0, 0.0;
  within << 0.05, 0.0, 0.0, 0.0, 0.005, 0.0;
  Values estimate = window.smoother.values();
  estimate.update(B(0), moved);
  estimate.update(B(1), within);
  EXPECT_EQ(builder.reintegrateMoved(window.smoother.graph(), estimate), 1);

  auto params_ptr = std::make_shared<const factors::ImuParams>(params);
  factors::ImuPreintegration expected(params_ptr, moved);
  expected.addSamplesBetween(stream, 0.0, 1.0);
  const factors::ImuPreintegration& first = imuFactorFrom(window.smoother.graph(), B(0)).preintegration();
  EXPECT_EQ(first.biasHat(), moved);
  EXPECT_LT((first.deltaAlpha() - expected.deltaAlpha()).norm(), 1e-12);
  EXPECT_LT((first.deltaBeta() - expected.deltaBeta()).norm(), 1e-12);
  EXPECT_LT(Rot3::Log(first.deltaRotation().inverse() * expected.deltaRotation()).norm(), 1e-12);
  EXPECT_LT((first.jacobian() - expected.jacobian()).norm(), 1e-9);
  // The factor that did not move keeps its integration about the zero bias.
  const factors::ImuPreintegration& second = imuFactorFrom(window.smoother.graph(), B(1)).preintegration();
  factors::ImuPreintegration at_zero(params_ptr, Vector6::Zero());
  at_zero.addSamplesBetween(stream, 1.0, 2.0);
  EXPECT_EQ(second.biasHat(), Vector6::Zero());
  EXPECT_LT((second.deltaAlpha() - at_zero.deltaAlpha()).norm(), 1e-12);
  // The integration the moved factor had before is not the expected one (the test can fail).
  factors::ImuPreintegration first_at_zero(params_ptr, Vector6::Zero());
  first_at_zero.addSamplesBetween(stream, 0.0, 1.0);
  EXPECT_GT((first_at_zero.deltaAlpha() - expected.deltaAlpha()).norm(), 1e-3);
  // Nothing is left to re-integrate at the same estimate.
  EXPECT_EQ(builder.reintegrateMoved(window.smoother.graph(), estimate), 0);
}

}  // namespace
}  // namespace imgiv::estimator
