// ImuFactorBuilder: the continued pre-integration against one from scratch, and a keyframe's
// predicted states against the closed form of a constant acceleration from rest.
#include <gtest/gtest.h>

#include <stdexcept>

#include "imgiv/core/fixed_lag_smoother.h"
#include "imgiv/core/rot3.h"
#include "imgiv/estimator/imu_factor_builder.h"
#include "imgiv/estimator/window_update.h"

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
  FixedLagSmootherParams params;
  params.lag_keyframes = 10;
  FixedLagSmoother smoother(params);
  FactorKeyframes keyframe_of;
  WindowUpdate update(smoother, keyframe_of);
  update.insert(P(0), Eigen::Vector3d::Zero().eval(), 0.0);
  update.insert(Q(0), Rot3(), 0.0);
  update.insert(V(0), Eigen::Vector3d::Zero().eval(), 0.0);
  update.insert(B(0), Vector6::Zero().eval(), 0.0);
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

}  // namespace
}  // namespace imgiv::estimator
