#pragma once
// Test problems for the core suites: a linear factor over vector variables of any size 1–15,
// and random sparse least-squares problems of VIO shape (states in a chain, landmarks seen
// by a few states, priors), built so that a dense solve can check every number.
#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/factor.h"
#include "imgiv/core/factor_graph.h"
#include "imgiv/core/values.h"

namespace imgiv::testing {

/// |a − b| / |b| in the Frobenius norm: how far a number is from its dense reference.
inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

/// Inserts a zero vector of runtime size n (1 ≤ n ≤ 15) as a fixed-size Eigen vector.
inline void insertZeroVector(Values& values, Key key, int n) {
  switch (n) {
#define IMGIV_CASE(N) \
  case N: values.insert(key, Eigen::Matrix<double, N, 1>::Zero().eval()); break;
    IMGIV_CASE(1) IMGIV_CASE(2) IMGIV_CASE(3) IMGIV_CASE(4) IMGIV_CASE(5) IMGIV_CASE(6) IMGIV_CASE(7)
    IMGIV_CASE(8) IMGIV_CASE(9) IMGIV_CASE(10) IMGIV_CASE(11) IMGIV_CASE(12) IMGIV_CASE(13)
    IMGIV_CASE(14) IMGIV_CASE(15)
#undef IMGIV_CASE
    default: throw std::invalid_argument("insertZeroVector: size out of range");
  }
}

/// e(x) = Σ A_i x_i − z over vector variables.
class LinearFactor final : public Factor {
 public:
  LinearFactor(std::vector<Key> keys, std::vector<Eigen::MatrixXd> A, Eigen::VectorXd z,
               NoiseModel::shared_ptr noise, SensorBlock block = SensorBlock::kOther, std::int64_t id = -1)
      : Factor(std::move(keys), std::move(noise), block, id), A_(std::move(A)), z_(std::move(z)) {}

  bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                     std::vector<Eigen::MatrixXd>* H) const override {
    error = -z_;
    for (std::size_t i = 0; i < keys().size(); ++i) {
      error += A_[i] * zeros(values).localCoordinates(keys()[i], values);
      if (H) (*H)[i] = A_[i];
    }
    return true;
  }
  const std::vector<Eigen::MatrixXd>& A() const { return A_; }
  const Eigen::VectorXd& z() const { return z_; }

 private:
  // The origin of every vector variable (x ⊖ 0 = x).
  const Values& zeros(const Values& values) const {
    if (zeros_.size() != keys().size()) {
      zeros_ = Values();
      for (Key k : keys()) insertZeroVector(zeros_, k, values.dim(k));
    }
    return zeros_;
  }
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd z_;
  mutable Values zeros_;
};

struct RandomProblem {
  FactorGraph graph;
  Values values;  // all zeros
  std::vector<Key> states, landmarks;
};

/// states chained by odometry-like factors, each landmark seen by 3–6 nearby states with
/// 2-row factors, a prior on the first state and a few priors elsewhere.
inline RandomProblem makeVioShapedProblem(int n_states, int n_landmarks, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> state_dim(6, 15), landmark_dim(1, 3), seen(3, 6);
  std::uniform_real_distribution<double> sigma(0.5, 2.0);
  auto randomMatrix = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = normal(rng);
    return M;
  };
  auto randomVector = [&](int r) {
    Eigen::VectorXd v(r);
    for (int i = 0; i < r; ++i) v[i] = normal(rng);
    return v;
  };
  RandomProblem p;
  std::vector<int> dims;
  for (int s = 0; s < n_states; ++s) {
    const Key k = Symbol('x', s);
    const int n = state_dim(rng);
    insertZeroVector(p.values, k, n);
    p.states.push_back(k);
    dims.push_back(n);
  }
  // Prior on the first state and on every tenth.
  for (int s = 0; s < n_states; s += 10) {
    const int n = dims[s];
    p.graph.emplace<LinearFactor>(std::vector<Key>{p.states[s]}, std::vector<Eigen::MatrixXd>{randomMatrix(n, n) + 5.0 * Eigen::MatrixXd::Identity(n, n)},
                                  randomVector(n), NoiseModel::Isotropic(n, 1.0), SensorBlock::kPrior, s);
  }
  // Odometry: full-rank rows linking consecutive states.
  for (int s = 0; s + 1 < n_states; ++s) {
    const int m = dims[s + 1];
    Eigen::VectorXd sig(m);
    for (int i = 0; i < m; ++i) sig[i] = sigma(rng);
    p.graph.emplace<LinearFactor>(std::vector<Key>{p.states[s], p.states[s + 1]},
                                  std::vector<Eigen::MatrixXd>{randomMatrix(m, dims[s]), randomMatrix(m, m) + 4.0 * Eigen::MatrixXd::Identity(m, m)},
                                  randomVector(m), NoiseModel::Diagonal(sig), SensorBlock::kImu, s);
  }
  // Landmarks: each seen by a few states in a local window.
  std::uniform_int_distribution<int> first_state(0, std::max(0, n_states - 8));
  for (int l = 0; l < n_landmarks; ++l) {
    const Key lk = Symbol('l', l);
    const int n = landmark_dim(rng);
    insertZeroVector(p.values, lk, n);
    p.landmarks.push_back(lk);
    const int s0 = first_state(rng);
    const int count = seen(rng);
    std::set<int> observers;
    std::uniform_int_distribution<int> pick(s0, std::min(n_states - 1, s0 + 7));
    while (static_cast<int>(observers.size()) < std::min(count, std::min(n_states, 8))) observers.insert(pick(rng));
    for (int s : observers)
      p.graph.emplace<LinearFactor>(std::vector<Key>{p.states[s], lk},
                                    std::vector<Eigen::MatrixXd>{randomMatrix(2, dims[s]), randomMatrix(2, n)}, randomVector(2),
                                    NoiseModel::Isotropic(2, sigma(rng)), SensorBlock::kVision, l);
  }
  return p;
}

}  // namespace imgiv::testing
