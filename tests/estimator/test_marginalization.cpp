// The estimator's marginalization prior against a dense Schur complement computed here from
// the stacked whitened Jacobian of the factors touching the oldest keyframe, on the window
// the estimator builds from a simulated sports-field run; and the status reasons of
// addGnss before initialization.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "imgiv/core/schur_marginalization.h"
#include "imgiv/estimator/estimator.h"
#include "dataset_feed.h"
#include "sim_dataset.h"

namespace imgiv::estimator {
namespace {

using namespace imgiv::symbol_shorthand;

TEST(EstimatorMarginalization, PriorEqualsDenseSchurComplement) {
  const std::string data = testing::simulatedDataset(40.0, false);
  EstimatorOptions eo;
  eo.gravity_magnitude = 9.78772785394422;
  Estimator est(eo);
  testing::feedDataset(data, est, 1e-9, [&](double t, const std::vector<factors::SatelliteMeasurement>& meas) {
    est.addGnss(t, meas);
    return est.marginalizations() < 5;
  });
  ASSERT_GE(est.marginalizations(), 5) << "the window never filled";
  const FactorGraph& graph = est.graph();
  const Values& values = est.values();
  // The oldest keyframe in the window.
  std::uint64_t oldest = ~0ull;
  for (Key k : values.keys())
    if (symbolChr(k) == 'p') oldest = std::min(oldest, symbolIndex(k));
  const std::vector<Key> M{P(oldest), Q(oldest), V(oldest), B(oldest), C(oldest), D(oldest)};
  const auto handles = factorsTouching(graph, M);
  const MarginalizationResult res = marginalize(graph, values, handles, M);
  ASSERT_TRUE(res.prior);

  // Dense: columns M then the prior's keys.
  std::vector<Key> cols_keys = M;
  for (Key k : res.prior->keys()) cols_keys.push_back(k);
  std::map<Key, int> offset;
  int n = 0;
  for (Key k : cols_keys) { offset[k] = n; n += values.dim(k); }
  int rows = 0;
  for (auto h : handles) rows += graph.at(h)->dim();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, n);
  Eigen::VectorXd b(rows);
  int r = 0;
  for (auto h : handles) {
    const auto& f = graph.at(h);
    LinearizedFactor lf;
    ASSERT_TRUE(f->linearize(values, lf));
    for (std::size_t j = 0; j < f->keys().size(); ++j)
      J.block(r, offset.at(f->keys()[j]), f->dim(), values.dim(f->keys()[j])) += lf.A[j];
    b.segment(r, f->dim()) = lf.b;
    r += f->dim();
  }
  const int m = offset.at(res.prior->keys().front());
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd g = J.transpose() * b;
  const Eigen::MatrixXd Hmm = H.topLeftCorner(m, m);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hmm);
  const Eigen::MatrixXd Hs = H.bottomRightCorner(n - m, n - m) - H.bottomLeftCorner(n - m, m) * ldlt.solve(H.topRightCorner(m, n - m));
  const Eigen::VectorXd gs = g.tail(n - m) - H.bottomLeftCorner(n - m, m) * ldlt.solve(g.head(m));
  const double rel_h = (res.hessian - Hs).norm() / Hs.norm();
  const double rel_g = (res.gradient - gs).norm() / std::max(gs.norm(), 1e-12);
  const Eigen::MatrixXd RtR = res.prior->R().transpose() * res.prior->R();
  const double rel_r = (RtR - Hs).norm() / Hs.norm();
  std::cout << "marginalized keyframe " << oldest << ": " << handles.size() << " factors, " << rows << " rows, "
            << m << " marginalized + " << n - m << " kept columns; |ΔH|/|H| = " << rel_h << ", |Δg|/|g| = " << rel_g
            << ", |RᵀR − H*|/|H*| = " << rel_r << ", dropped directions " << res.dropped_directions << "\n";
  EXPECT_LT(rel_h, 1e-8);
  EXPECT_LT(rel_g, 1e-6);
  EXPECT_LT(rel_r, 1e-8);
  std::filesystem::remove_all(data);
}

TEST(EstimatorStatus, ReasonsBeforeInitialization) {
  Estimator est;
  factors::SatelliteMeasurement m;
  auto r = est.addGnss(100.0, {m});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, EpochStatus::kNotInitialized);
  EXPECT_EQ(r->reason, "no IMU data up to the epoch");
  for (int i = 0; i <= 400; ++i)
    est.addImu({99.0 + i * 0.005, Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d::Zero()});
  r = est.addGnss(100.5, {m});  // a later epoch: a repeated epoch time is rejected as input
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, EpochStatus::kNotInitialized);
  EXPECT_EQ(r->reason, "too few satellites for a snapshot fix");
  EXPECT_FALSE(est.initialized());
}

}  // namespace
}  // namespace imgiv::estimator
