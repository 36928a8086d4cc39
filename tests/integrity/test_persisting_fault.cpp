// The G mode's satellite fault that started at an older keyframe and persists
// (persisting_fault.h) on the toy window, with the GNSS test over its newest three epochs (at
// uneven times), against dense algebra, with and without the satellites' bias states:
// * each start's subspace holds the satellite's pseudorange and Doppler steps and ramps that
//   begin at that epoch (least squares leaves nothing of them), not a step of an earlier epoch;
// * it equals the span built here from the least-squares line b + r t through the tested epochs
//   (normal equations per kind), and its slope is √(kᵀ D⁻¹ k) over that span;
// * the monitor's worst member is the dense max over the union, no random direction of the union
//   (3000 per satellite) beats it, its reported direction attains it, and every slope is finite.
#include <cmath>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/persisting_fault.h"
#include "integrity_toy_window.h"

using namespace imgiv;
using namespace imgiv::integrity;

namespace {

constexpr double kEpochT[5] = {0.0, 0.5, 1.2, 1.6, 2.3};
constexpr int kFirstTested = 2;  // epochs 2–4 are tested

struct Satellite {
  std::vector<SatelliteRow> rows;
  std::vector<int> epoch;  // per row
};

// Each satellite's rows of the window in order: 12 GNSS rows per epoch; σ < 1 m is a Doppler.
std::map<std::int64_t, Satellite> satellites(const SparseLinearSystem& system, const std::vector<int>& gnss) {
  std::map<std::int64_t, Satellite> out;
  for (std::size_t i = 0; i < gnss.size(); ++i) {
    const RowInfo& r = system.rowInfo()[static_cast<std::size_t>(gnss[i])];
    const int e = static_cast<int>(i / 12);
    Satellite& s = out[r.id];
    s.rows.push_back({gnss[i], kEpochT[e], r.sigma < 1.0 ? 'd' : 'p', e >= kFirstTested});
    s.epoch.push_back(e);
  }
  return out;
}

// The span of start epoch a, built from its definition: per tested row a column; on the older
// rows of its kind from a on, the least-squares line b + r t through the kind's values at the
// tested epochs 2, 3, 4 (the normal equations of the 3 × 2 Vandermonde matrix), whitened.
Eigen::MatrixXd denseSpan(const Satellite& s, const std::vector<RowInfo>& info, int a) {
  std::vector<int> tested;
  for (std::size_t i = 0; i < s.rows.size(); ++i)
    if (s.rows[i].tested) tested.push_back(static_cast<int>(i));
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(s.rows.size()), static_cast<Eigen::Index>(tested.size()));
  Eigen::Matrix<double, 3, 2> V;
  for (int e = 0; e < 3; ++e) V.row(e) << 1.0, kEpochT[kFirstTested + e];
  for (std::size_t c = 0; c < tested.size(); ++c) {
    const std::size_t j = static_cast<std::size_t>(tested[c]);
    U(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(c)) = 1.0;
    Eigen::Vector3d f = Eigen::Vector3d::Zero();  // the physical fault of this column at epochs 2, 3, 4
    f[s.epoch[j] - kFirstTested] = info[static_cast<std::size_t>(s.rows[j].row)].sigma;
    const Eigen::Vector2d br = (V.transpose() * V).ldlt().solve(V.transpose() * f);
    for (std::size_t i = 0; i < s.rows.size(); ++i)
      if (!s.rows[i].tested && s.rows[i].kind == s.rows[j].kind && s.epoch[i] >= a)
        U(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) =
            (br[0] + br[1] * s.rows[i].t_s) / info[static_cast<std::size_t>(s.rows[i].row)].sigma;
  }
  return U;
}

// A step (ramp) of one kind from epoch a on: b (t − t_a) or b, whitened.
Eigen::VectorXd physicalFault(const Satellite& s, const std::vector<RowInfo>& info, int a, char kind, bool ramp) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.rows.size()));
  for (std::size_t i = 0; i < s.rows.size(); ++i)
    if (s.rows[i].kind == kind && s.epoch[i] >= a)
      u[static_cast<Eigen::Index>(i)] = (ramp ? s.rows[i].t_s - kEpochT[a] + 0.3 : 1.0) / info[static_cast<std::size_t>(s.rows[i].row)].sigma;
  return u;
}

double outsideSpan(const Eigen::MatrixXd& U, const Eigen::VectorXd& u) {
  const Eigen::VectorXd c = U.colPivHouseholderQr().solve(u);
  return (U * c - u).norm() / u.norm();
}

struct Dense {
  Eigen::MatrixXd S_TJ, K_J;  // S̃ (test rows × the satellite's rows), K (3 × its rows)
  double ratio(int q, const Eigen::VectorXd& u) const { return std::abs(K_J.row(q).dot(u)) / (S_TJ * u).norm(); }
  double slope(int q, const Eigen::MatrixXd& U) const {
    const Eigen::MatrixXd SU = S_TJ * U;
    const Eigen::VectorXd k = (K_J * U).row(q).transpose();
    return std::sqrt(k.dot((SU.transpose() * SU).ldlt().solve(k)));
  }
};

Dense denseOf(const imgiv::integrity::testing::ToyWindow& w, const std::vector<int>& test, const Satellite& s) {
  const Eigen::MatrixXd K = w.G * w.Hinv * w.A.transpose();
  Dense d{Eigen::MatrixXd(static_cast<Eigen::Index>(test.size()), static_cast<Eigen::Index>(s.rows.size())),
          Eigen::MatrixXd(3, static_cast<Eigen::Index>(s.rows.size()))};
  for (std::size_t j = 0; j < s.rows.size(); ++j) {
    d.K_J.col(static_cast<Eigen::Index>(j)) = K.col(s.rows[j].row);
    for (std::size_t i = 0; i < test.size(); ++i)
      d.S_TJ(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = w.S(test[i], s.rows[j].row);
  }
  return d;
}

}  // namespace

TEST(PersistingFault, HoldsTheStepsAndRampsFromEachStartAndItsSlopeIsTheDenseMaxOverTheUnion) {
  for (const bool biases : {false, true}) {
    auto w = imgiv::integrity::testing::makeToyWindow(5, 4, 29, 3.0, biases);
    FusedAnalysis fa(*w->marginals, w->G);
    auto [alloc, specs] = imgiv::integrity::testing::toyMonitor(fa);
    const std::vector<int> gnss = fa.rowsOf(SensorBlock::kGnss);
    ASSERT_EQ(gnss.size(), 5u * 12u);
    const std::vector<int> test(gnss.begin() + kFirstTested * 12, gnss.end());
    const auto& info = w->system->rowInfo();
    specs[0].test_rows = test;
    const auto sats = satellites(*w->system, gnss);
    std::vector<PersistingFault> faults;
    std::vector<Dense> dense;
    double worst_dense = 0.0;
    for (const auto& [id, s] : sats) {
      faults.push_back(persistingSatelliteFault(info, s.rows));
      const PersistingFault& f = faults.back();
      ASSERT_EQ(f.subspaces.members.size(), 2u) << "starts at epochs 0 and 1";
      EXPECT_EQ(f.start_t_s, (std::vector<double>{kEpochT[0], kEpochT[1]}));
      dense.push_back(denseOf(*w, test, s));
      const std::vector<SubspaceSlope> slopes = memberSubspaceSlopes(fa, f.subspaces, test);
      for (int a = 0; a < 2; ++a) {
        const Eigen::MatrixXd& M = f.subspaces.members[static_cast<std::size_t>(a)];
        const Eigen::MatrixXd U = denseSpan(s, info, a);
        EXPECT_LT((M - U).cwiseAbs().maxCoeff(), 1e-12) << id << " start " << a;
        for (char kind : {'p', 'd'})
          for (bool ramp : {false, true})
            EXPECT_LT(outsideSpan(M, physicalFault(s, info, a, kind, ramp)), 1e-10) << id << " start " << a << kind << ramp;
        if (a == 1) {
          EXPECT_GT(outsideSpan(M, physicalFault(s, info, 0, 'p', false)), 0.1) << id;
        }
        for (int q = 0; q < 3; ++q) {
          const double d = dense.back().slope(q, U);
          ASSERT_TRUE(std::isfinite(slopes[static_cast<std::size_t>(a)].slope[q]));
          EXPECT_NEAR(slopes[static_cast<std::size_t>(a)].slope[q], d, 1e-6 * d) << id << " start " << a << " axis " << q;
          if (q < 2) worst_dense = std::max(worst_dense, d);
        }
      }
      specs[0].subspace_unions.push_back(f.subspaces);
    }
    const EpochIntegrity ei = evaluateFused(fa, specs, alloc, 6.0);
    const WorstFault& worst = ei.worst_union_faults[0];
    ASSERT_GE(worst.subspace, 0);
    EXPECT_NEAR(worst.slope, worst_dense, 1e-6 * worst_dense);
    const std::size_t j = static_cast<std::size_t>(worst.subspace);
    EXPECT_NEAR(dense[j].ratio(worst.axis, worst.coefficients), worst.slope, 1e-7 * worst.slope);
    std::mt19937 rng(biases ? 11u : 12u);
    std::normal_distribution<double> n01;
    double sampled = 0.0;
    for (std::size_t i = 0; i < faults.size(); ++i)
      for (int n = 0; n < 3000; ++n) {
        const Eigen::MatrixXd& M = faults[i].subspaces.members[static_cast<std::size_t>(n % 2)];
        const Eigen::VectorXd u = M * Eigen::VectorXd::NullaryExpr(M.cols(), [&] { return n01(rng); });
        for (int q = 0; q < 2; ++q) sampled = std::max(sampled, dense[i].ratio(q, u));
      }
    EXPECT_GE(worst.slope, sampled * (1 - 1e-9));
    EXPECT_GT(sampled, 0.2 * worst.slope);  // the search is in the right range
    for (int q = 0; q < 3; ++q) EXPECT_TRUE(std::isfinite(ei.terms[0].max_slope[q])) << q;
  }
}
