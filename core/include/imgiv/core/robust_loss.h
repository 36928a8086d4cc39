#pragma once
// Robust losses ρ(s) of the squared whitened residual norm s, minimized by iteratively
// reweighted least squares: each linearization scales a factor's whitened rows by √w with
// w = ρ'(s) (the weight is kept so that the final weights are visible).
#include <memory>

namespace imgiv {

class RobustLoss {
 public:
  using shared_ptr = std::shared_ptr<const RobustLoss>;
  virtual ~RobustLoss() = default;
  /// ρ(s); ρ(s) = s for the plain least-squares loss.
  virtual double rho(double s) const = 0;
  /// w(s) = ρ'(s), the IRLS weight.
  virtual double weight(double s) const = 0;
};

/// Huber: ρ(s) = s for √s ≤ k, 2k√s − k² beyond.
class HuberLoss final : public RobustLoss {
 public:
  explicit HuberLoss(double k);
  double rho(double s) const override;
  double weight(double s) const override;

 private:
  double k_;
};

/// Cauchy: ρ(s) = k² log(1 + s/k²).
class CauchyLoss final : public RobustLoss {
 public:
  explicit CauchyLoss(double k);
  double rho(double s) const override;
  double weight(double s) const override;

 private:
  double k_;
};

}  // namespace imgiv
