#include "imgiv_ceres_adapter.h"

#include <stdexcept>

#include "imgiv/core/rot3.h"
#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/factors/pseudorange_factor.h"
#include "native_cost_functions.h"

namespace imgiv::bench {

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V3 = Eigen::Vector3d;
using V4 = Eigen::Matrix<double, 4, 1>;
using V6 = Eigen::Matrix<double, 6, 1>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void copyIn(Values& v, Key key, VariableKind kind, const double* p) {
  switch (kind) {
    case VariableKind::kVector1: v.update(key, V1(Eigen::Map<const V1>(p))); break;
    case VariableKind::kVector3: v.update(key, V3(Eigen::Map<const V3>(p))); break;
    case VariableKind::kVector4: v.update(key, V4(Eigen::Map<const V4>(p))); break;
    case VariableKind::kVector6: v.update(key, V6(Eigen::Map<const V6>(p))); break;
    case VariableKind::kRot3: v.update(key, Rot3(Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(p)))); break;
  }
}
void insert(Values& v, Key key, VariableKind kind, const double* p) {
  switch (kind) {
    case VariableKind::kVector1: v.insert(key, V1(Eigen::Map<const V1>(p))); break;
    case VariableKind::kVector3: v.insert(key, V3(Eigen::Map<const V3>(p))); break;
    case VariableKind::kVector4: v.insert(key, V4(Eigen::Map<const V4>(p))); break;
    case VariableKind::kVector6: v.insert(key, V6(Eigen::Map<const V6>(p))); break;
    case VariableKind::kRot3: v.insert(key, Rot3(Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(p)))); break;
  }
}
// The window's camera extrinsic, variable kinds and ECEF anchor (that of its first
// pseudorange: the estimator has one anchor for the whole run).
NativeContext nativeContext(const ReferenceWindow& w) {
  NativeContext c;
  c.T_bc = w.T_bc;
  c.kinds = &w.kinds;
  for (FactorHandle h : w.graph.handles()) {
    const Factor* f = w.graph.at(h).get();
    if (auto* pr = dynamic_cast<const factors::PseudorangeFactor*>(f)) c.anchor = pr->anchor();
    if (auto* cp = dynamic_cast<const factors::CorrelatedPseudorangeFactor*>(f)) c.anchor = cp->pseudorange().anchor();
    if (c.anchor) break;
  }
  return c;
}

void copyOut(const Values& v, Key key, VariableKind kind, double* p) {
  switch (kind) {
    case VariableKind::kVector1: {
      Eigen::Map<V1> out(p);
      out = v.at<V1>(key);
      break;
    }
    case VariableKind::kVector3: {
      Eigen::Map<V3> out(p);
      out = v.at<V3>(key);
      break;
    }
    case VariableKind::kVector4: {
      Eigen::Map<V4> out(p);
      out = v.at<V4>(key);
      break;
    }
    case VariableKind::kVector6: {
      Eigen::Map<V6> out(p);
      out = v.at<V6>(key);
      break;
    }
    case VariableKind::kRot3: {
      Eigen::Map<Eigen::Quaterniond> out(p);
      out = v.at<Rot3>(key).quaternion();
      break;
    }
  }
}
}  // namespace

void toParameters(const Values& v, Key key, VariableKind kind, double* p) { copyOut(v, key, kind, p); }

int ambientSize(VariableKind kind) {
  switch (kind) {
    case VariableKind::kVector1: return 1;
    case VariableKind::kVector3: return 3;
    case VariableKind::kVector4: return 4;
    case VariableKind::kVector6: return 6;
    case VariableKind::kRot3: return 4;
  }
  return 0;
}
int tangentSize(VariableKind kind) { return kind == VariableKind::kRot3 ? 3 : ambientSize(kind); }

bool Rot3Manifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Rot3 R{Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(x))};
  Eigen::Map<Eigen::Quaterniond> out(x_plus_delta);
  out = R.retract(Eigen::Map<const V3>(delta)).quaternion();
  return true;
}
bool Rot3Manifold::PlusJacobian(const double*, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<3>().setIdentity();
  return true;
}
bool Rot3Manifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Rot3 Rx{Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(x))};
  const Rot3 Ry{Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(y))};
  Eigen::Map<V3> out(y_minus_x);
  out = Rx.localCoordinates(Ry);
  return true;
}
bool Rot3Manifold::MinusJacobian(const double*, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<3>().setIdentity();
  return true;
}

ImgivCostFunction::ImgivCostFunction(Factor::shared_ptr factor, const std::map<Key, VariableKind>& kinds,
                                     const Values& init)
    : factor_(std::move(factor)) {
  set_num_residuals(factor_->dim());
  for (Key k : factor_->keys()) {
    const VariableKind kind = kinds.at(k);
    kinds_.push_back(kind);
    mutable_parameter_block_sizes()->push_back(ambientSize(kind));
    std::vector<double> buffer(ambientSize(kind));
    copyOut(init, k, kind, buffer.data());
    insert(values_, k, kind, buffer.data());
  }
  error_.resize(factor_->dim());
}

bool ImgivCostFunction::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const auto& keys = factor_->keys();
  for (std::size_t i = 0; i < keys.size(); ++i) copyIn(values_, keys[i], kinds_[i], parameters[i]);
  const int m = factor_->dim();
  if (jacobians == nullptr) {
    if (!factor_->evaluateError(values_, error_, nullptr)) return false;
    factor_->noiseModel().whitenInPlace(error_);
    Eigen::Map<Eigen::VectorXd>(residuals, m) = error_;
    return true;
  }
  if (!factor_->linearize(values_, linearized_) || !linearized_.valid) return false;
  Eigen::Map<Eigen::VectorXd>(residuals, m) = linearized_.b;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const int na = ambientSize(kinds_[i]), nt = tangentSize(kinds_[i]);
    Eigen::Map<RowMajor> J(jacobians[i], m, na);
    J.leftCols(nt) = linearized_.A[i];
    if (na > nt) J.rightCols(na - nt).setZero();
  }
  return true;
}

CeresWindow::CeresWindow(const ReferenceWindow& window, CeresCosts costs) : w_(window) {
  int size = 0;
  for (Key k : w_.graph.keys()) {
    offset_[k] = size;
    size += ambientSize(w_.kinds.at(k));
  }
  storage_.resize(size);
  write(w_.initial);
  initial_ = storage_;
  ceres::Problem::Options options;
  problem_ = std::make_unique<ceres::Problem>(options);
  // Parameter blocks in key order, so that the columns are in a known order.
  for (Key k : w_.graph.keys()) {
    const VariableKind kind = w_.kinds.at(k);
    if (kind == VariableKind::kRot3 && costs == CeresCosts::kNative)
      problem_->AddParameterBlock(block(k), 4, new ceres::EigenQuaternionManifold);
    else if (kind == VariableKind::kRot3)
      problem_->AddParameterBlock(block(k), 4, new Rot3Manifold);
    else
      problem_->AddParameterBlock(block(k), ambientSize(kind));
    keys_.push_back(k);
  }
  const NativeContext context = nativeContext(w_);
  for (FactorHandle h : w_.graph.handles()) {
    const Factor::shared_ptr& f = w_.graph.at(h);
    if (f->robustLoss() != nullptr) throw std::runtime_error("CeresWindow: robust losses are not wrapped");
    std::vector<double*> blocks;
    for (Key k : f->keys()) blocks.push_back(block(k));
    ceres::CostFunction* cost = costs == CeresCosts::kNative ? makeNativeCostFunction(f, w_.initial, context)
                                                             : new ImgivCostFunction(f, w_.kinds, w_.initial);
    residual_blocks_.push_back(problem_->AddResidualBlock(cost, nullptr, blocks));
  }
}

void CeresWindow::write(const Values& v) {
  for (const auto& [k, off] : offset_) copyOut(v, k, w_.kinds.at(k), storage_.data() + off);
}

void CeresWindow::reset() { storage_ = initial_; }

Values CeresWindow::values() const {
  Values v;
  for (const auto& [k, off] : offset_) insert(v, k, w_.kinds.at(k), storage_.data() + off);
  return v;
}

std::shared_ptr<ceres::ParameterBlockOrdering> CeresWindow::schurOrdering() const {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (const auto& [k, off] : offset_) {
    const bool landmark = w_.ordering.groupOf(k) == 0;
    ordering->AddElementToGroup(const_cast<double*>(storage_.data()) + off, landmark ? 0 : 1);
  }
  return ordering;
}

}  // namespace imgiv::bench
