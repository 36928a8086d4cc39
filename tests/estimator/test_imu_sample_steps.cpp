// The I mode's faults from a sample inside an interval (imgiv/estimator/imu_sample_steps.h):
// each member of an interval's union, combined over its basis, is the whitened change of the
// interval's pre-integrated increments when the sensor steps (or ramps) from that sample on (a
// factor re-integrated from faulty samples, central differences), continued by the later
// intervals' steps (and ramps) of the same axis.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "imgiv/core/key.h"
#include "imgiv/estimator/imu_sample_steps.h"
#include "imgiv/factors/imu_factor.h"

namespace imgiv::estimator {
namespace {

using factors::ImuSample;

// 0.45 s at about 200 Hz from t0, uneven times, turning and accelerating on every axis.
std::vector<ImuSample> turningSamples(double t0 = 10.0) {
  std::vector<ImuSample> s;
  for (int k = 0; k <= 90; ++k) {
    const double t = t0 + k * 0.005 + (k % 3 == 1 ? 7e-4 : 0.0);
    s.push_back(ImuSample{t, Eigen::Vector3d(0.8 * std::sin(3 * t), 0.5 * std::cos(2 * t), 9.81 + 0.3 * std::sin(t)),
                          Eigen::Vector3d(0.2, -0.4 * std::cos(t), 0.6 + 0.1 * std::sin(5 * t))});
  }
  return s;
}

factors::ImuFactor factorOf(const std::vector<ImuSample>& samples) {
  factors::ImuPreintegration pim(std::make_shared<factors::ImuParams>());
  for (const ImuSample& s : samples) pim.addSample(s);
  using namespace imgiv::symbol_shorthand;
  return factors::ImuFactor(P(0), Q(0), V(0), B(0), P(1), Q(1), V(1), B(1), pim, 0);
}

// The increments (Δα, Δβ, δθ) of b against a, δθ = Log(ΔR_aᵀ ΔR_b).
Eigen::Matrix<double, 9, 1> incrementChange(const factors::ImuFactor& a, const factors::ImuFactor& b) {
  Eigen::Matrix<double, 9, 1> d;
  d << b.preintegration().deltaAlpha() - a.preintegration().deltaAlpha(),
      b.preintegration().deltaBeta() - a.preintegration().deltaBeta(),
      Rot3::Log(a.preintegration().deltaRotation().between(b.preintegration().deltaRotation()));
  return d;
}

// The whitened change of f's increments (15 rows, the bias rows 0) when the reading of axis c
// (accelerometer x, y, z, gyroscope x, y, z) gains fault(t_k) · h at every sample, per unit h.
template <class Fault>
Eigen::VectorXd faultChange(const std::vector<ImuSample>& samples, int c, Fault fault) {
  const double h = 1e-5;
  std::vector<ImuSample> up = samples, down = samples;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    (c < 3 ? up[k].acc : up[k].gyr)[c % 3] += fault(samples[k].t_s) * h;
    (c < 3 ? down[k].acc : down[k].gyr)[c % 3] -= fault(samples[k].t_s) * h;
  }
  Eigen::VectorXd d = Eigen::VectorXd::Zero(15);
  d.head<9>() = incrementChange(factorOf(down), factorOf(up)) / (2 * h);
  factorOf(samples).noiseModel().whitenInPlace(d);
  return d;
}

// The part of a combined direction on rows [row0, row0 + 15).
Eigen::VectorXd onRows(const integrity::FaultDirection& d, int row0) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(15);
  for (std::size_t r = 0; r < d.rows.size(); ++r)
    if (d.rows[r] >= row0 && d.rows[r] < row0 + 15) out[d.rows[r] - row0] += d.values[static_cast<Eigen::Index>(r)];
  return out;
}

TEST(ImuSampleSteps, EachMemberIsTheWhitenedStepFromItsSampleContinuedByTheLaterIntervals) {
  const std::vector<ImuSample> samples = turningSamples();
  const factors::ImuFactor f = factorOf(samples);
  const int row0 = 40;
  std::vector<integrity::FaultDirection> later(6);  // stand-ins for the later intervals' steps
  for (int a = 0; a < 6; ++a) {
    later[static_cast<std::size_t>(a)].rows = {200 + a, 210};
    later[static_cast<std::size_t>(a)].values = Eigen::Vector2d(1.0 + a, -0.5);
  }
  const integrity::SubspaceUnion u = imuSampleFaultUnion(f, row0, imuIntervalInfluence(f), false, later, {});
  ASSERT_EQ(u.basis.size(), 15u);
  ASSERT_EQ(u.members.size(), samples.size() - 1);  // every sample after the first
  for (std::size_t m : {std::size_t{1}, std::size_t{2}, std::size_t{45}, samples.size() - 1}) {
    const Eigen::MatrixXd& M = u.members[m - 1];
    ASSERT_EQ(M.rows(), 15);
    ASSERT_EQ(M.cols(), 6);
    const double tm = samples[m].t_s;
    for (int c = 0; c < 6; ++c) {
      const Eigen::VectorXd expect = faultChange(samples, c, [&](double t) { return t >= tm ? 1.0 : 0.0; });
      const integrity::FaultDirection d = integrity::combineFaults(u.basis, M.col(c));
      Eigen::VectorXd own = Eigen::VectorXd::Zero(15), rest = Eigen::VectorXd::Zero(11);
      for (std::size_t r = 0; r < d.rows.size(); ++r) {
        if (d.rows[r] >= row0 && d.rows[r] < row0 + 15) own[d.rows[r] - row0] += d.values[static_cast<Eigen::Index>(r)];
        else if (d.rows[r] >= 200) rest[d.rows[r] - 200] += d.values[static_cast<Eigen::Index>(r)];
        else ADD_FAILURE() << "row " << d.rows[r];
      }
      EXPECT_LT((own - expect).norm(), 1e-6 * expect.norm()) << "sample " << m << " axis " << c << "\n"
                                                               << own.transpose() << "\n" << expect.transpose();
      Eigen::VectorXd want = Eigen::VectorXd::Zero(11);
      want[c] = 1.0 + c;
      want[10] = -0.5;
      EXPECT_LT((rest - want).norm(), 1e-12) << "sample " << m << " axis " << c;
    }
  }
  // The newest interval: no later steps, the 9 increment rows alone.
  const integrity::SubspaceUnion newest = imuSampleFaultUnion(f, row0, imuIntervalInfluence(f), false, {}, {});
  ASSERT_EQ(newest.basis.size(), 9u);
  ASSERT_EQ(newest.members.size(), samples.size() - 1);
  EXPECT_EQ(newest.members.front().rows(), 9);
  EXPECT_LT((newest.members.front() - u.members.front().topRows<9>()).norm(), 1e-15);
}


TEST(ImuSampleSteps, EachRampMemberIsTheRampFromItsSampleOnThisIntervalAndTheNext) {
  const std::vector<ImuSample> a = turningSamples(10.0);
  const std::vector<ImuSample> b = turningSamples(a.back().t_s);  // the next interval, from a's end
  const factors::ImuFactor fa = factorOf(a), fb = factorOf(b);
  const int row_a = 40, row_b = 100;
  // The later interval's six axis steps, by re-integration; its ramps from a's end, as the
  // estimator builds them.
  std::vector<integrity::FaultDirection> later_steps(6), later_ramps(6);
  for (int c = 0; c < 6; ++c) {
    later_steps[static_cast<std::size_t>(c)].values = faultChange(b, c, [](double) { return 1.0; });
    for (int r = 0; r < 15; ++r) later_steps[static_cast<std::size_t>(c)].rows.push_back(row_b + r);
  }
  appendImuRampAxes(fb, row_b, imuIntervalInfluence(fb), a.back().t_s, later_ramps);
  const integrity::SubspaceUnion u =
      imuSampleFaultUnion(fa, row_a, imuIntervalInfluence(fa), true, later_steps, later_ramps);
  ASSERT_EQ(u.basis.size(), 21u);
  ASSERT_EQ(u.members.size(), a.size());  // every sample, the first (the keyframe's) included
  for (std::size_t m : {std::size_t{0}, std::size_t{1}, std::size_t{46}, a.size() - 1}) {
    const Eigen::MatrixXd& M = u.members[m];
    ASSERT_EQ(M.rows(), 21);
    ASSERT_EQ(M.cols(), 12);
    const double tm = a[m].t_s;
    for (int c = 0; c < 6; ++c) {
      auto step = [&](double t) { return t >= tm ? 1.0 : 0.0; };
      auto ramp = [&](double t) { return t >= tm ? t - tm : 0.0; };
      const integrity::FaultDirection ds = integrity::combineFaults(u.basis, M.col(c));
      const integrity::FaultDirection dr = integrity::combineFaults(u.basis, M.col(6 + c));
      const Eigen::VectorXd want_sa = faultChange(a, c, step), want_ra = faultChange(a, c, ramp);
      const Eigen::VectorXd want_sb = faultChange(b, c, step), want_rb = faultChange(b, c, ramp);
      EXPECT_LT((onRows(ds, row_a) - want_sa).norm(), 1e-6 * want_sa.norm()) << "step, sample " << m << " axis " << c;
      EXPECT_LT((onRows(ds, row_b) - want_sb).norm(), 1e-6 * want_sb.norm()) << "step, sample " << m << " axis " << c;
      if (m + 1 < a.size())
        EXPECT_LT((onRows(dr, row_a) - want_ra).norm(), 1e-6 * want_ra.norm()) << "ramp, sample " << m << " axis " << c;
      else  // from the last sample the ramp is 0 on this interval
        EXPECT_LT(onRows(dr, row_a).norm(), 1e-9 * want_rb.norm()) << "ramp, last sample, axis " << c;
      EXPECT_LT((onRows(dr, row_b) - want_rb).norm(), 1e-6 * want_rb.norm()) << "ramp, sample " << m << " axis " << c;
    }
  }
}

TEST(ImuSampleSteps, TheInfluenceSumsAreTheStepAndTheRampFromTheIntervalsStart) {
  const std::vector<ImuSample> a = turningSamples(10.0);
  const factors::ImuFactor f = factorOf(a);
  const ImuIntervalInfluence in = imuIntervalInfluence(f);
  EXPECT_DOUBLE_EQ(in.t_start, a.front().t_s);
  EXPECT_DOUBLE_EQ(in.t_end, a.back().t_s);
  std::vector<integrity::FaultDirection> ramps(6);
  const double origin = a.front().t_s - 0.3;  // a ramp begun 0.3 s before the interval
  appendImuRampAxes(f, 0, in, origin, ramps);
  for (int c = 0; c < 6; ++c) {
    const Eigen::VectorXd want = faultChange(a, c, [&](double t) { return t - origin; });
    EXPECT_LT((onRows(ramps[static_cast<std::size_t>(c)], 0) - want).norm(), 1e-6 * want.norm()) << "axis " << c;
  }
}

}  // namespace
}  // namespace imgiv::estimator
