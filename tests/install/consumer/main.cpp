// A program outside the imgiv tree: a 1-D chain with a prior, solved and marginalized.
#include <cmath>
#include <iostream>

#include <imgiv/core/factor.h>
#include <imgiv/core/factor_graph.h>
#include <imgiv/core/marginals.h>
#include <imgiv/core/nonlinear_optimizer.h>
#include <imgiv/core/version.h>

using namespace imgiv;
using Vec1 = Eigen::Matrix<double, 1, 1>;

// e = x_j − x_i − z (or x_i − z for a prior).
class Difference final : public Factor {
 public:
  Difference(std::vector<Key> keys, double z, double sigma)
      : Factor(keys, NoiseModel::Isotropic(1, sigma), SensorBlock::kOther), z_(z) {}
  bool evaluateError(const Values& v, Eigen::Ref<Eigen::VectorXd> e, std::vector<Eigen::MatrixXd>* H) const override {
    if (keys().size() == 1) {
      e[0] = v.at<Vec1>(keys()[0])[0] - z_;
      if (H) (*H)[0](0, 0) = 1.0;
    } else {
      e[0] = v.at<Vec1>(keys()[1])[0] - v.at<Vec1>(keys()[0])[0] - z_;
      if (H) (*H)[0](0, 0) = -1.0, (*H)[1](0, 0) = 1.0;
    }
    return true;
  }

 private:
  double z_;
};

int main() {
  FactorGraph graph;
  Values values;
  graph.emplace<Difference>(std::vector<Key>{Symbol('x', 0)}, 0.0, 1.0);
  for (int i = 0; i < 3; ++i) graph.emplace<Difference>(std::vector<Key>{Symbol('x', i), Symbol('x', i + 1)}, 1.0, 1.0);
  for (int i = 0; i < 4; ++i) values.insert(Symbol('x', i), Vec1(0.0));
  NonlinearOptimizer optimizer;
  optimizer.optimize(graph, values);
  Marginals marginals(graph, values);
  // Random walk: var(x3) = 1 + 3 = 4.
  const double var = marginals.marginalCovariance(Symbol('x', 3))(0, 0);
  const double x3 = values.at<Vec1>(Symbol('x', 3))[0];
  if (std::abs(var - 4.0) > 1e-9 || std::abs(x3 - 3.0) > 1e-9) {
    std::cout << "consumer wrong: x3 = " << x3 << ", var = " << var << "\n";
    return 1;
  }
  std::cout << "consumer ok: x3 = " << x3 << ", var(x3) = " << var << ", imgiv " << kVersion << "\n";
  return 0;
}
