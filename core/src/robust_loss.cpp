#include "imgiv/core/robust_loss.h"

#include <cmath>
#include <stdexcept>

namespace imgiv {

HuberLoss::HuberLoss(double k) : k_(k) {
  if (!(k > 0.0)) throw std::invalid_argument("HuberLoss: threshold k must be positive");
}
double HuberLoss::rho(double s) const {
  const double r = std::sqrt(s);
  return r <= k_ ? s : 2.0 * k_ * r - k_ * k_;
}
double HuberLoss::weight(double s) const {
  const double r = std::sqrt(s);
  return r <= k_ ? 1.0 : k_ / r;
}

CauchyLoss::CauchyLoss(double k) : k_(k) {
  if (!(k > 0.0)) throw std::invalid_argument("CauchyLoss: scale k must be positive");
}
double CauchyLoss::rho(double s) const { return k_ * k_ * std::log1p(s / (k_ * k_)); }
double CauchyLoss::weight(double s) const { return 1.0 / (1.0 + s / (k_ * k_)); }

}  // namespace imgiv
