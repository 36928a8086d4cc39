#include "imgiv/sim/gravity.h"

#include <cmath>

namespace imgiv::sim {

double normalGravity(double lat_rad, double h_m) {
  // WGS-84: γ_e = 9.7803253359 m/s², k = 0.00193185265241, e² = 0.00669437999013.
  const double s2 = std::sin(lat_rad) * std::sin(lat_rad);
  const double gamma = 9.7803253359 * (1.0 + 0.00193185265241 * s2) / std::sqrt(1.0 - 0.00669437999013 * s2);
  return gamma - 3.086e-6 * h_m;
}

}  // namespace imgiv::sim
