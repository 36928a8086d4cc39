// The clocks of a GPS-only receiver in a window of 30 s keyframes, as GnssFactorBuilder makes
// them (the clock links of a TCXO's process noise): once the marginalization prior has dropped
// the first keyframe's clock prior (its information below its eigenvalue cut), the GLONASS,
// Galileo and BeiDou clocks, which no pseudorange reaches, are three directions without
// information of the window's H (dense eigen-decomposition, tests/common/null_space.h), and the
// loose inter-system bias priors of the unobserved clocks leave none, with the GPS clock and
// the drift where the pseudoranges alone put them.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/key.h"
#include "imgiv/core/nonlinear_optimizer.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/prior_factor.h"
#include "null_space.h"

namespace {
using namespace imgiv;
using namespace imgiv::symbol_shorthand;
using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;

constexpr double kC = 299792458.0;
constexpr int kKeyframes = 10;
constexpr double kDt = 30.0;
constexpr double kDrift = 417.0;  // m/s, 1.39 ppm
// A GPS clock "measurement": the GPS component alone (σ 1 m), the pseudoranges' information
// on the clock when the position is known.
class GpsClockRow : public Factor {
 public:
  GpsClockRow(Key c, double value) : Factor({c}, NoiseModel::Isotropic(1, 1.0), SensorBlock::kGnss), value_(value) {}
  bool evaluateError(const Values& v, Eigen::Ref<Eigen::VectorXd> e, std::vector<Eigen::MatrixXd>* H) const override {
    e[0] = v.at<Vec4>(keys()[0])[0] - value_;
    if (H) {
      (*H)[0].setZero();
      (*H)[0](0, 0) = 1.0;
    }
    return true;
  }

 private:
  double value_;
};

FactorGraph clockWindow(bool isb_priors, Values& values) {
  FactorGraph graph;
  const double q_b = 1e-19 * kC * kC, q_d = 4e-19 * kC * kC;  // the replay datasets' TCXO
  for (int k = 0; k < kKeyframes; ++k) {
    const double gps_clock = 1.0e5 + kDrift * kDt * k;
    values.insert(C(k), Vec4(Vec4::Constant(gps_clock)));
    values.insert(D(k), Vec1(Vec1::Constant(0.0)));
    graph.add(std::make_shared<GpsClockRow>(C(k), gps_clock));
    // The priors' mean as the window would predict it with the drift still 0: 12.5 km a
    // keyframe off the clocks, which a prior on the clocks themselves would pull the drift by.
    if (isb_priors)
      graph.add(std::make_shared<factors::InterSystemBiasPriorFactor>(C(k), std::vector<int>{1, 2, 3}, 0,
                                                                      Vec4(Vec4::Constant(1.0e5)), 1000.0));
    if (k == 0) continue;
    graph.add(std::make_shared<factors::ClockBiasFactor>(
        C(k - 1), C(k), D(k - 1), kDt, factors::ClockBiasFactor::noiseFromDensities(q_b, q_d, kDt)));
    graph.add(std::make_shared<factors::ClockDriftFactor>(D(k - 1), D(k),
                                                          factors::ClockDriftFactor::noiseFromDensity(q_d, kDt)));
  }
  return graph;
}

TEST(UnobservedClocks, ThreeFreeClocksWithoutTheirPriorAndNoneWithIt) {
  Values v0;
  const FactorGraph without = clockWindow(false, v0);
  const imgiv::testing::NullSpaceReport free_clocks = imgiv::testing::nullSpace(without, v0, 1e-12);
  std::cout << free_clocks.text();
  ASSERT_EQ(free_clocks.directions.size(), 3u);
  for (const imgiv::testing::NullDirection& d : free_clocks.directions) {
    // Each a common offset of R, E and C over the keyframes: no GPS or drift component.
    for (const auto& [name, w] : d.components) {
      EXPECT_TRUE(name.find("[0]") == std::string::npos && name[0] == 'c') << name;
    }
  }
  Values v1;
  const FactorGraph with = clockWindow(true, v1);
  EXPECT_TRUE(imgiv::testing::nullSpace(with, v1, 1e-12).directions.empty()) << imgiv::testing::nullSpace(with, v1, 1e-12).text();

  // The solve: the drift where the GPS clocks put it (417 m/s, started at 0), the GPS clocks
  // unchanged (they fit exactly), the other clocks a GPS clock's offset by their priors' 0.
  OptimizerParams params;
  params.method = OptimizerParams::Method::kGaussNewton;
  NonlinearOptimizer optimizer(params);
  const OptimizerResult res = optimizer.optimize(with, v1);
  for (int k = 0; k + 1 < kKeyframes; ++k) EXPECT_NEAR(v1.at<Vec1>(D(k))(0), kDrift, 1e-6) << k;
  for (int k = 0; k < kKeyframes; ++k) {
    const Vec4 c = v1.at<Vec4>(C(k));
    EXPECT_NEAR(c[0], 1.0e5 + kDrift * kDt * k, 1e-6);
    for (int s = 1; s < 4; ++s) EXPECT_NEAR(c[s] - c[0], 0.0, 1e-6);
  }
  EXPECT_LT(res.final_cost, 1e-9);
}

}  // namespace
