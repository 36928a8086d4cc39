#pragma once
// The (near) null space of a factor graph's information matrix H = AᵀA at given values, by
// variable name: the eigenvectors of the dense H whose eigenvalue is at most
// relative_tolerance · λ_max, each written as the variables' components it moves
// ("c20[1] 0.71"). For diagnosing a window the solver calls rank deficient (a gauge left free,
// a state no row reaches); dense, so for windows of a few thousand unknowns at most.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/key.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/core/values.h"

namespace imgiv::testing {

struct NullDirection {
  double eigenvalue = 0.0;
  double relative = 0.0;  // eigenvalue / λ_max
  /// The components the direction moves, |weight| ≥ min_weight, largest first.
  std::vector<std::pair<std::string, double>> components;
};

struct NullSpaceReport {
  double lambda_max = 0.0;
  int dimension = 0;
  std::vector<NullDirection> directions;  // smallest eigenvalue first
  std::vector<std::pair<std::string, double>> largest;  // the direction of λ_max
  /// One line per direction: "1.2e-17 (rel 3e-27): c20[1] 1.00".
  std::string text() const {
    std::ostringstream os;
    os << "information matrix " << dimension << "x" << dimension << ", lambda_max " << lambda_max << ": "
       << directions.size() << " direction(s) without information; lambda_max along";
    for (const auto& [name, w] : largest) os << " " << name << " " << w;
    os << "\n";
    for (const NullDirection& d : directions) {
      os << "  " << d.eigenvalue << " (rel " << d.relative << "):";
      for (const auto& [name, w] : d.components) os << " " << name << " " << w;
      os << "\n";
    }
    return os.str();
  }
};

/// The directions of H at values with eigenvalue ≤ relative_tolerance · λ_max (the pivot test
/// of CholmodFactorization is 1e-12 relative to a column's diagonal; the marginalization's
/// eigenvalue cut is 1e-12 relative to λ_max).
inline NullSpaceReport nullSpace(const FactorGraph& graph, const Values& values, double relative_tolerance = 1e-12,
                                 double min_weight = 0.05) {
  SparseLinearSystem system(graph, values);
  system.linearize(values);
  const Eigen::MatrixXd H = system.denseHessian();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  NullSpaceReport report;
  report.dimension = static_cast<int>(H.rows());
  report.lambda_max = eig.eigenvalues().maxCoeff();
  {
    const Eigen::VectorXd v = eig.eigenvectors().col(H.rows() - 1);
    for (int c = 0; c < v.size(); ++c)
      if (std::fabs(v(c)) >= min_weight) {
        const int b = system.blockOfColumn(c);
        report.largest.emplace_back(keyToString(system.keys()[b]) + "[" + std::to_string(c - system.blockOffset(b)) + "]", v(c));
      }
  }
  for (int j = 0; j < H.rows(); ++j) {
    const double lambda = eig.eigenvalues()(j);
    if (lambda > relative_tolerance * report.lambda_max) continue;
    NullDirection d;
    d.eigenvalue = lambda;
    d.relative = lambda / report.lambda_max;
    const Eigen::VectorXd v = eig.eigenvectors().col(j);
    for (int c = 0; c < v.size(); ++c) {
      if (std::fabs(v(c)) < min_weight) continue;
      const int b = system.blockOfColumn(c);
      d.components.emplace_back(keyToString(system.keys()[b]) + "[" + std::to_string(c - system.blockOffset(b)) + "]",
                                v(c));
    }
    std::sort(d.components.begin(), d.components.end(),
              [](const auto& a, const auto& b) { return std::fabs(a.second) > std::fabs(b.second); });
    report.directions.push_back(std::move(d));
  }
  return report;
}

}  // namespace imgiv::testing
