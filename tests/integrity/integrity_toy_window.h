#pragma once
// A small linear-Gaussian window of GNSS/INS/vision shape for the integrity tests: K epochs
// of a state x_k = (p, v) and a clock c_k, six satellites per epoch (pseudorange rows on
// [p_k, c_k] and Doppler-like rows on v_k, id = satellite), IMU-like rows linking consecutive states (id = interval),
// landmarks seen from every epoch (2 rows, id = landmark), a prior on x_0 and a clock random
// walk. Everything is linear, so a dense solve checks every number.
#include <cmath>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "core_test_problems.h"
#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/marginals.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/integrity/fused_analysis.h"
#include "imgiv/integrity/integrity_monitor.h"
#include "imgiv/integrity/risk_allocation.h"

namespace imgiv::integrity::testing {

struct ToyWindow {
  FactorGraph graph;
  Values values;
  std::vector<Key> states, clocks, landmarks;
  std::unique_ptr<SparseLinearSystem> system;
  std::unique_ptr<CholmodFactorization> chol;
  std::unique_ptr<Marginals> marginals;
  Eigen::MatrixXd G;  // 3 × n: position of the newest state
  int epochs = 0;

  // Dense reference.
  Eigen::MatrixXd A, Hinv, S;  // S = I − A H⁻¹ Aᵀ
  Eigen::VectorXd b;
};

// satellite_biases: each pseudorange also reads a bias state of its satellite at its epoch
// (m, a random walk between epochs, a prior at the first), as the estimator's multipath states.
inline std::unique_ptr<ToyWindow> makeToyWindow(int epochs, int n_landmarks, unsigned seed, double sigma_gnss = 3.0,
                                                bool satellite_biases = false) {
  using imgiv::testing::LinearFactor;
  auto w = std::make_unique<ToyWindow>();
  w->epochs = epochs;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  auto randomVector = [&](int r) {
    Eigen::VectorXd v(r);
    for (int i = 0; i < r; ++i) v[i] = normal(rng);
    return v;
  };
  for (int k = 0; k < epochs; ++k) {
    w->states.push_back(Symbol('x', k));
    w->clocks.push_back(Symbol('c', k));
    imgiv::testing::insertZeroVector(w->values, w->states.back(), 6);
    imgiv::testing::insertZeroVector(w->values, w->clocks.back(), 1);
  }
  for (int l = 0; l < n_landmarks; ++l) {
    w->landmarks.push_back(Symbol('l', l));
    imgiv::testing::insertZeroVector(w->values, w->landmarks.back(), 3);
  }
  // Prior on x_0 and on the first clock.
  w->graph.emplace<LinearFactor>(std::vector<Key>{w->states[0]}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(6, 6)},
                                 randomVector(6), NoiseModel::Isotropic(6, 10.0), SensorBlock::kPrior, 0);
  // Satellites: fixed line-of-sight directions above the horizon, slowly moving.
  const int n_sat = 6;
  std::vector<double> az(n_sat), el(n_sat);
  for (int s = 0; s < n_sat; ++s) {
    az[s] = 2.0 * M_PI * (s + 0.3 * unif(rng)) / n_sat;
    el[s] = 0.25 + 1.1 * unif(rng);
  }
  const double dt = 1.0;
  for (int k = 0; k < epochs; ++k) {
    for (int s = 0; s < n_sat; ++s) {
      const double a = az[s] + 0.01 * k, e = el[s];
      Eigen::MatrixXd Jx = Eigen::MatrixXd::Zero(1, 6);
      Jx(0, 0) = -std::cos(e) * std::sin(a);
      Jx(0, 1) = -std::cos(e) * std::cos(a);
      Jx(0, 2) = -std::sin(e);
      Eigen::MatrixXd Jc = Eigen::MatrixXd::Ones(1, 1);
      std::vector<Key> keys{w->states[k], w->clocks[k]};
      std::vector<Eigen::MatrixXd> J{Jx, Jc};
      const Key m = Symbol('m', static_cast<std::uint64_t>(100 * s + k));
      if (satellite_biases) {
        imgiv::testing::insertZeroVector(w->values, m, 1);
        keys.push_back(m);
        J.push_back(Eigen::MatrixXd::Ones(1, 1));
      }
      w->graph.emplace<LinearFactor>(keys, J, randomVector(1), NoiseModel::Isotropic(1, sigma_gnss * (1.0 + 0.5 * s / n_sat)),
                                     SensorBlock::kGnss, 100 + s);
      if (satellite_biases && k == 0)
        w->graph.emplace<LinearFactor>(std::vector<Key>{m}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Ones(1, 1)},
                                       randomVector(1), NoiseModel::Isotropic(1, 2.0), SensorBlock::kPrior, 100 + s);
      else if (satellite_biases)
        w->graph.emplace<LinearFactor>(std::vector<Key>{Symbol('m', static_cast<std::uint64_t>(100 * s + k - 1)), m},
                                       std::vector<Eigen::MatrixXd>{-Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1)},
                                       randomVector(1), NoiseModel::Isotropic(1, 0.5), SensorBlock::kOther, 100 + s);
      // Doppler-like row on v_k (same line of sight), so that IMU velocity rows are redundant.
      Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(1, 6);
      Jv.rightCols(3) = Jx.leftCols(3);
      w->graph.emplace<LinearFactor>(std::vector<Key>{w->states[k]}, std::vector<Eigen::MatrixXd>{Jv}, randomVector(1),
                                     NoiseModel::Isotropic(1, 0.2), SensorBlock::kGnss, 100 + s);
    }
    if (k + 1 < epochs) {
      // p_{k+1} − p_k − v_k dt, v_{k+1} − v_k.
      Eigen::MatrixXd Ja = Eigen::MatrixXd::Zero(6, 6), Jb = Eigen::MatrixXd::Identity(6, 6);
      Ja.topLeftCorner(3, 3) = -Eigen::Matrix3d::Identity();
      Ja.topRightCorner(3, 3) = -dt * Eigen::Matrix3d::Identity();
      Ja.bottomRightCorner(3, 3) = -Eigen::Matrix3d::Identity();
      Eigen::VectorXd sig(6);
      sig << 0.05, 0.05, 0.05, 0.1, 0.1, 0.1;
      w->graph.emplace<LinearFactor>(std::vector<Key>{w->states[k], w->states[k + 1]}, std::vector<Eigen::MatrixXd>{Ja, Jb},
                                     randomVector(6), NoiseModel::Diagonal(sig), SensorBlock::kImu, k);
      w->graph.emplace<LinearFactor>(std::vector<Key>{w->clocks[k], w->clocks[k + 1]},
                                     std::vector<Eigen::MatrixXd>{-Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1)},
                                     randomVector(1), NoiseModel::Isotropic(1, 30.0), SensorBlock::kOther, k);
    }
    for (int l = 0; l < n_landmarks; ++l) {
      Eigen::MatrixXd Jp = Eigen::MatrixXd::Zero(2, 6), Jl(2, 3);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) {
          Jp(i, j) = normal(rng);
          Jl(i, j) = -Jp(i, j) + 0.3 * normal(rng);
        }
      w->graph.emplace<LinearFactor>(std::vector<Key>{w->states[k], w->landmarks[l]}, std::vector<Eigen::MatrixXd>{Jp, Jl},
                                     randomVector(2), NoiseModel::Isotropic(2, 0.5), SensorBlock::kVision, l);
    }
  }
  w->system = std::make_unique<SparseLinearSystem>(w->graph, w->values);
  w->system->linearize(w->values);
  w->chol = std::make_unique<CholmodFactorization>();
  w->chol->analyze(*w->system);
  w->chol->factorize(*w->system);
  w->marginals = std::make_unique<Marginals>(*w->system, *w->chol);
  const int n = w->system->dimension();
  w->G = Eigen::MatrixXd::Zero(3, n);
  const int off = w->system->blockOffset(w->system->blockIndex(w->states.back()));
  w->G.block(0, off, 3, 3) = Eigen::Matrix3d::Identity();
  // Dense reference.
  w->A = w->system->denseJacobian();
  w->b = w->system->whitenedErrors();
  w->Hinv = (w->A.transpose() * w->A).inverse();
  w->S = Eigen::MatrixXd::Identity(w->A.rows(), w->A.rows()) - w->A * w->Hinv * w->A.transpose();
  return w;
}

// The toy window's dense A and b without the rows `removed` (each once): a dense re-solve's inputs.
inline std::pair<Eigen::MatrixXd, Eigen::VectorXd> withoutRows(const ToyWindow& w, const std::vector<int>& removed) {
  std::vector<char> drop(static_cast<std::size_t>(w.A.rows()), 0);
  for (int r : removed) drop[static_cast<std::size_t>(r)] = 1;
  Eigen::MatrixXd A_O(w.A.rows() - static_cast<Eigen::Index>(removed.size()), w.A.cols());
  Eigen::VectorXd b_O(A_O.rows());
  for (Eigen::Index r = 0, o = 0; r < w.A.rows(); ++r)
    if (!drop[static_cast<std::size_t>(r)]) {
      A_O.row(o) = w.A.row(r);
      b_O(o++) = w.b(r);
    }
  return {A_O, b_O};
}

// The monitor's inputs on the toy window: the risk allocation of its six satellites and one
// block spec per sensor over all of that block's rows (P_FA 1e-5, P_MD 1).
struct ToyMonitor {
  RiskAllocation allocation;
  std::vector<BlockSpec> specs;
};

inline ToyMonitor toyMonitor(const FusedAnalysis& fa) {
  RiskConfig rc;
  rc.num_satellites = 6;
  ToyMonitor m{allocateRisk(rc), {}};
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision})
    m.specs.push_back({b, fa.rowsOf(b), {}, {}, 1e-5, 1.0});
  return m;
}

}  // namespace imgiv::integrity::testing
