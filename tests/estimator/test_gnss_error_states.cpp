// The Gauss-Markov chains of the correlated GNSS errors across a tracking gap: a satellite seen
// for 10 s, hidden for 30 s and seen again, beside one seen throughout, through a fixed-lag
// window of 10 keyframes whose oldest states are marginalized (core's Schur complement). The
// marginal covariance of the newest states must equal that of the same linear Gaussian model
// solved densely over all its states at once (the smoothed Kalman answer), built here without
// GnssErrorStates: x_{j} = φ x_{i} + w, φ = exp(−Δt/τ), var w = 1 − φ², N(0, 1) for the first
// state, one state a keyframe for the multipath, one a block for the ionosphere and the zenith
// troposphere, and a constant c (a position-like state every pseudorange sees, prior σ 10 m).
// Forgetting the chain at the gap (the restart it replaced) makes c overconfident: the slow
// ionosphere error of the first 10 s and of the last 10 s is then counted as two draws.
#include <cmath>
#include <deque>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "imgiv/core/marginals.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/estimator/gnss_error_states.h"

using namespace imgiv;
using namespace imgiv::estimator;

namespace {
using Vector1 = Eigen::Matrix<double, 1, 1>;

constexpr double kDt = 0.5, kTauMp = 15.0, kTauIono = 1800.0, kTauTropo = 1800.0, kSigmaWhite = 0.3;
constexpr int kKeyframes = 100, kBlock = 10, kWindow = 10;
constexpr double kPriorC = 10.0;
const Key kC = Symbol('c', 0);

double geometry(int sat) { return sat == 1 ? 1.0 : 0.5; }  // ∂z/∂c

bool visible(int sat, int k) { return sat == 2 || k < 20 || k >= 80; }  // sat 1: hidden 10-40 s

factors::SatelliteMeasurement measurement(int sat, int k) {
  factors::SatelliteMeasurement m;
  m.sat_id = sat;
  m.sigma_multipath_m = 0.4 + 0.01 * k * sat;  // σ changing with elevation
  m.multipath_tau_s = kTauMp;
  m.sigma_ionosphere_m = 0.6 + 0.002 * k;
  m.ionosphere_tau_s = kTauIono;
  m.sigma_troposphere_zenith_m = 0.03;
  m.troposphere_mapping = sat == 1 ? 1.8 : 1.2;
  m.troposphere_tau_s = kTauTropo;
  return m;
}

// z = Σ s_i x_i + ε: the pseudorange's error-state part (the geometry is not needed here).
// z = g c + Σ s_i x_i + ε: a pseudorange's constant and error-state parts.
class ErrorSumFactor : public Factor {
 public:
  ErrorSumFactor(double g, std::vector<factors::CorrelatedPseudorangeFactor::ErrorTerm> terms, std::vector<Key> keys)
      : Factor(std::move(keys), NoiseModel::Isotropic(1, kSigmaWhite), SensorBlock::kGnss, 0), g_(g),
        terms_(std::move(terms)) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e, std::vector<Eigen::MatrixXd>* H) const override {
    e(0) = g_ * values.at<Vector1>(kC)(0);
    if (H) (*H)[0](0, 0) = g_;
    for (std::size_t i = 0; i < terms_.size(); ++i) {
      e(0) += terms_[i].scale_m * values.at<Vector1>(terms_[i].key)(0);
      if (H) (*H)[i + 1](0, 0) = terms_[i].scale_m;
    }
    return true;
  }

 private:
  double g_;
  std::vector<factors::CorrelatedPseudorangeFactor::ErrorTerm> terms_;
};

class PriorC : public Factor {
 public:
  PriorC() : Factor({kC}, NoiseModel::Isotropic(1, kPriorC), SensorBlock::kPrior) {}
  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> e, std::vector<Eigen::MatrixXd>* H) const override {
    e(0) = values.at<Vector1>(kC)(0);
    if (H) (*H)[0](0, 0) = 1.0;
    return true;
  }
};

// The joint covariance of sat 1's newest multipath and ionosphere states, the troposphere and c.
using Answer = Eigen::Matrix4d;

// The fixed-lag window over GnssErrorStates.
Answer slidingWindow(double min_correlation) {
  GnssErrorStates states(GnssErrorStates::Options{kBlock, min_correlation});
  FactorGraph graph;
  Values values;
  values.insert(kC, Vector1::Zero().eval());
  graph.add(std::make_shared<PriorC>());
  std::deque<int> window;
  std::vector<Key> newest;
  for (int k = 0; k < kKeyframes; ++k) {
    const double t = kDt * k;
    for (int sat : {1, 2}) {
      if (!visible(sat, k)) continue;
      std::vector<Factor::shared_ptr> links;
      auto terms = states.termsFor(measurement(sat, k), static_cast<std::uint64_t>(k), t, values, values, links);
      for (auto& f : links) graph.add(f);
      std::vector<Key> keys{kC};
      for (const auto& term : terms) keys.push_back(term.key);
      if (sat == 1) newest = {keys[1], keys[2], keys[3], kC};
      graph.add(std::make_shared<ErrorSumFactor>(geometry(sat), terms, keys));
    }
    window.push_back(k);
    if (static_cast<int>(window.size()) > kWindow) {
      window.pop_front();
      const std::vector<Key> leaving = states.leaving(static_cast<std::uint64_t>(window.front()), t);
      if (leaving.empty()) continue;
      const std::vector<FactorHandle> handles = factorsTouching(graph, leaving);
      MarginalizationResult res = marginalize(graph, values, handles, leaving);
      for (FactorHandle h : handles) graph.remove(h);
      for (Key key : leaving) values.erase(key);
      if (res.prior) graph.add(res.prior);
    }
  }
  const Marginals marginals(graph, values);
  return marginals.jointMarginalCovariance(newest);
}

// The same model written out densely: every state of every chain, the information matrix of
// all measurements, links and first-state priors, inverted.
Answer denseReference() {
  struct ChainState {
    int index;
    double t;
  };
  std::map<std::pair<int, int>, std::vector<ChainState>> chains;  // (kind, sat) → states
  std::map<std::tuple<int, int, int>, int> index;                // (kind, sat, epoch) → column
  struct Row {
    std::vector<std::pair<int, double>> a;
    double sigma;
  };
  std::vector<Row> rows;
  index[std::make_tuple(-1, 0, 0)] = 0;  // c
  rows.push_back({{{0, 1.0}}, kPriorC});
  auto state = [&](int kind, int sat, int epoch, double t, double tau) {
    const auto key = std::make_tuple(kind, sat, epoch);
    if (auto it = index.find(key); it != index.end()) return it->second;
    const int col = static_cast<int>(index.size());
    index[key] = col;
    auto& chain = chains[{kind, sat}];
    if (chain.empty()) {
      rows.push_back({{{col, 1.0}}, 1.0});
    } else {
      const double phi = std::exp(-(t - chain.back().t) / tau);
      rows.push_back({{{col, 1.0}, {chain.back().index, -phi}}, std::sqrt(1.0 - phi * phi)});
    }
    chain.push_back({col, t});
    return col;
  };
  std::vector<int> newest;
  for (int k = 0; k < kKeyframes; ++k) {
    const double t = kDt * k;
    for (int sat : {1, 2}) {
      if (!visible(sat, k)) continue;
      const factors::SatelliteMeasurement m = measurement(sat, k);
      const int mp = state(0, sat, k, t, kTauMp);
      const int io = state(1, sat, k / kBlock, t, kTauIono);
      const int tr = state(2, 0, k / kBlock, t, kTauTropo);
      rows.push_back({{{0, geometry(sat)}, {mp, m.sigma_multipath_m}, {io, m.sigma_ionosphere_m},
                       {tr, m.sigma_troposphere_zenith_m * m.troposphere_mapping}},
                      kSigmaWhite});
      if (sat == 1) newest = {mp, io, tr, 0};
    }
  }
  const int n = static_cast<int>(index.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (const Row& r : rows)
    for (const auto& [i, ai] : r.a)
      for (const auto& [j, aj] : r.a) H(i, j) += ai * aj / (r.sigma * r.sigma);
  const Eigen::MatrixXd P = H.inverse();
  Answer out;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out(i, j) = P(newest[i], newest[j]);
  return out;
}

}  // namespace

TEST(GnssErrorStates, ChainsAcrossAGapMatchTheDenseModel) {
  const Answer reference = denseReference();
  const Answer window = slidingWindow(1e-4);
  EXPECT_LT((window - reference).cwiseAbs().maxCoeff(), 1e-9 * reference.cwiseAbs().maxCoeff())
      << "window\n" << window << "\nreference\n" << reference;
}

TEST(GnssErrorStates, ForgettingTheChainAtTheGapIsAnotherModel) {
  // min_correlation above 1: every chain's newest state leaves with its keyframes, so the
  // satellite comes back with fresh stationary priors: its ionosphere, correlated over 1800 s,
  // counts as a second independent draw, and c is overconfident.
  const Answer reference = denseReference();
  const Answer restarted = slidingWindow(2.0);
  EXPECT_LT(restarted(3, 3), 0.9 * reference(3, 3)) << restarted(3, 3) << " vs " << reference(3, 3);
}

TEST(GnssErrorStates, AStateIsForgottenWhenItsCorrelationHasFaded) {
  GnssErrorStates states(GnssErrorStates::Options{kBlock, 1e-4});
  Values values;
  std::vector<Factor::shared_ptr> links;
  states.termsFor(measurement(1, 0), 0, 0.0, values, values, links);
  EXPECT_EQ(states.size(), 3u);  // multipath, ionosphere, troposphere
  EXPECT_EQ(links.size(), 3u);   // their stationary priors
  // 100 s later (6.7 τ_mp): every state is still the newest of its chain and correlated.
  EXPECT_TRUE(states.leaving(50, 100.0).empty());
  // After 15 τ_mp the multipath correlation is e^-15 < 1e-4: it leaves, the others stay.
  const std::vector<Key> gone = states.leaving(50, 15.0 * kTauMp);
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(symbolChr(gone[0]), 'm');
  EXPECT_EQ(states.size(), 2u);
}
