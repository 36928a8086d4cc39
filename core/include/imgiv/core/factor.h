#pragma once
// Factor: a residual over a few variables, as GTSAM's NoiseModelFactor. A derived factor
// implements evaluateError (the unwhitened error and its Jacobians); whitening, robust
// reweighting and the row metadata of the integrity layer are this base class's job.
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/key.h"
#include "imgiv/core/noise_model.h"
#include "imgiv/core/revision.h"
#include "imgiv/core/robust_loss.h"
#include "imgiv/core/row_info.h"
#include "imgiv/core/values.h"

namespace imgiv {

/// A factor linearized at a point: minimize |Σᵢ A[i] δxᵢ + b|², rows whitened and reweighted.
struct LinearizedFactor {
  std::vector<Eigen::MatrixXd> A;  // one block per key, dim() × dim(key)
  Eigen::VectorXd b;               // whitened, reweighted error
  double robust_weight = 1.0;      // IRLS weight w = ρ'(s) used for the rows
  double cost = 0.0;               // ½ ρ(s), s = |Σ^{-1/2} e|²: what Factor::error returns
  bool valid = false;              // false when the factor could not be evaluated
  // The stamps (revision.h) of the factor and of its variables, in the order of its keys, that
  // the contents were computed at, as SparseLinearSystem records them; 0 when not known
  // (Factor::linearize clears it: only the system that recorded them vouches for them).
  Revision factor_revision = 0;
  std::vector<Revision> variable_revisions;
};

class Factor {
 public:
  using shared_ptr = std::shared_ptr<Factor>;

  /// keys: the variables, in the order of the Jacobians; noise: its dimension is the
  /// residual's; block and block_id: the rows' metadata; loss: nullptr for least squares.
  Factor(std::vector<Key> keys, NoiseModel::shared_ptr noise, SensorBlock block,
         std::int64_t block_id = -1, RobustLoss::shared_ptr loss = nullptr);
  virtual ~Factor() = default;

  const std::vector<Key>& keys() const { return keys_; }
  /// Residual dimension.
  int dim() const { return noise_->dim(); }
  const NoiseModel& noiseModel() const { return *noise_; }
  const RobustLoss* robustLoss() const { return loss_.get(); }
  SensorBlock block() const { return block_; }
  std::int64_t blockId() const { return block_id_; }
  /// What the rows state (row_info.h): a prior for SensorBlock::kPrior, a measurement otherwise,
  /// unless the factor says other (setRole).
  RowRole role() const { return role_; }
  /// Metadata of row i (0 ≤ i < dim()).
  RowInfo row(int i) const { return RowInfo{block_, block_id_, noise_->sigmas()[i], role_}; }

  /// The unwhitened error e(x) = h(x) − z; when H is not null, also its Jacobians with
  /// respect to the tangent space of each key, in the order of keys(). H arrives sized
  /// keys().size(), each block dim() × dim(key) (assigning to it does not allocate).
  /// Returns false when the error is undefined at x (e.g. a point behind the camera);
  /// the contents of error and H are then not used.
  virtual bool evaluateError(const Values& values, Eigen::Ref<Eigen::VectorXd> error,
                             std::vector<Eigen::MatrixXd>* H) const = 0;

  /// For a factor whose whitened Jacobian Ā = [A_0 … A_{n−1}] (the blocks side by side in the
  /// order of keys()) does not depend on the values: its Gram matrix ĀᵀĀ, formed once, which
  /// SparseLinearSystem then adds to H instead of forming it at every linearization (not used
  /// when the factor has a robust loss). nullptr (the default) otherwise.
  virtual const Eigen::MatrixXd* constantGram() const { return nullptr; }

  /// Whitened, robustly reweighted linearization at values. out is resized only when its
  /// shape differs, so a cached LinearizedFactor is refilled without allocation.
  bool linearize(const Values& values, LinearizedFactor& out) const;
  /// The whitened error Σ^{-1/2} e(x) (no robust weight); empty when evaluation fails.
  Eigen::VectorXd whitenedError(const Values& values) const;
  /// The cost ½ ρ(|Σ^{-1/2} e|²); +∞ when evaluation fails.
  double error(const Values& values) const;

  /// The stamp of the factor's content (revision.h): new at construction, kept by copies,
  /// renewed by markModified(). A linearization computed at the same factor and variable
  /// stamps is reused as it is (SparseLinearSystem::linearize).
  Revision revision() const { return revision_; }

 protected:
  /// A subclass that changes what evaluateError computes after construction (its measurement,
  /// its pre-integration, or state it points to) calls this, or stale linearizations stay in use.
  void markModified() { revision_ = newRevision(); }
  /// For a factor whose rows are not what its block says by default (a process model, an
  /// excluded measurement): called in its constructor.
  void setRole(RowRole role) { role_ = role; }

 private:
  std::vector<Key> keys_;
  NoiseModel::shared_ptr noise_;
  SensorBlock block_;
  std::int64_t block_id_;
  RowRole role_;
  RobustLoss::shared_ptr loss_;
  Revision revision_ = newRevision();
};

}  // namespace imgiv
