#pragma once
// CholmodFactorization::factorize does not factorize the same values of the same system twice
// (core: the estimator's LM step and covariance reuse the factor). A benchmark that
// times repeated factorizations of one system must make each call a real one: factorizeAfresh
// moves the first diagonal entry of H by one ulp, alternately up and down, before factorizing
// (H changes by 1e-16 relative; no copy of the values, so nothing else is timed).
#include <cmath>
#include <limits>

#include "imgiv/core/cholmod_factorization.h"
#include "imgiv/core/sparse_linear_system.h"

namespace imgiv::bench {

inline void factorizeAfresh(CholmodFactorization& chol, const SparseLinearSystem& system) {
  static bool up = true;
  double& h = const_cast<double&>(system.hessianValues()[system.diagonalPositions()[0]]);
  h = std::nextafter(h, up ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity());
  up = !up;
  chol.factorize(system);
}

}  // namespace imgiv::bench
