#pragma once
// Gaussian noise models: isotropic, diagonal and full covariance (whitened by the inverse of
// its Cholesky factor, Σ = L Lᵀ, whitened e = L⁻¹ e). Whitening is in place, allocation free.
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace imgiv {

class NoiseModel {
 public:
  using shared_ptr = std::shared_ptr<const NoiseModel>;

  /// σ for every one of dim rows. Throws std::invalid_argument unless σ > 0 and finite.
  static shared_ptr Isotropic(int dim, double sigma);
  /// σ per row.
  static shared_ptr Diagonal(const Eigen::VectorXd& sigmas);
  /// A full covariance; throws std::invalid_argument if it is not symmetric positive definite.
  static shared_ptr Gaussian(const Eigen::MatrixXd& covariance);

  int dim() const { return static_cast<int>(sigmas_.size()); }
  bool isDiagonal() const { return !full_; }
  /// σ of each row (the square root of the covariance diagonal).
  const Eigen::VectorXd& sigmas() const { return sigmas_; }
  /// The covariance Σ.
  Eigen::MatrixXd covariance() const;

  /// v ← Σ^{-1/2} v (vector or the rows of a matrix).
  void whitenInPlace(Eigen::Ref<Eigen::VectorXd> v) const;
  void whitenRowsInPlace(Eigen::Ref<Eigen::MatrixXd> H) const;
  /// The rows of every block whitened (a factor's Jacobian, one block per key) in one pass;
  /// false, with the blocks left partly whitened, when an entry was not finite before.
  bool whitenRowsOfFiniteBlocksInPlace(std::vector<Eigen::MatrixXd>& blocks) const;

 private:
  NoiseModel() = default;
  Eigen::VectorXd sigmas_;
  Eigen::VectorXd inv_sigmas_;
  /// Throws std::invalid_argument (naming who) when rows is not the noise's dimension.
  void checkRows(Eigen::Index rows, const char* who) const;
  /// x ← Σ^{-1/2} x for each of cols column-major columns of length rows = dim(), stride apart.
  void whitenColumns(double* x, Eigen::Index rows, Eigen::Index cols, Eigen::Index stride) const;
  bool full_ = false;
  bool isotropic_ = false;  // diagonal with one σ
  Eigen::MatrixXd L_;  // lower Cholesky factor of Σ, when full_
};

}  // namespace imgiv
