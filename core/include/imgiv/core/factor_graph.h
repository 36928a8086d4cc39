#pragma once
// FactorGraph: a container of factors addressed by stable handles. Removing a factor leaves
// its slot empty, so the handles of the others stay valid.
#include <cstddef>
#include <set>
#include <vector>

#include "imgiv/core/factor.h"

namespace imgiv {

using FactorHandle = std::size_t;

class FactorGraph {
 public:
  FactorHandle add(Factor::shared_ptr factor);
  template <class F, class... Args>
  FactorHandle emplace(Args&&... args) {
    return add(std::make_shared<F>(std::forward<Args>(args)...));
  }
  /// Removes a factor; throws std::out_of_range for a handle that holds none.
  void remove(FactorHandle handle);
  bool contains(FactorHandle handle) const {
    return handle < factors_.size() && factors_[handle] != nullptr;
  }
  const Factor::shared_ptr& at(FactorHandle handle) const;

  /// Number of factors present (empty slots not counted).
  std::size_t size() const { return count_; }
  /// Number of slots, present or removed: handles are < capacity().
  std::size_t capacity() const { return factors_.size(); }
  /// The slots; removed ones hold nullptr.
  const std::vector<Factor::shared_ptr>& slots() const { return factors_; }
  /// Handles of the present factors, in increasing order.
  std::vector<FactorHandle> handles() const;
  /// Keys referenced by any present factor.
  std::set<Key> keys() const;
  /// Total cost Σ ½ ρ(|whitened error|²).
  double error(const Values& values) const;
  /// Total residual rows of the present factors.
  int rows() const;

 private:
  std::vector<Factor::shared_ptr> factors_;
  std::size_t count_ = 0;
};

}  // namespace imgiv
