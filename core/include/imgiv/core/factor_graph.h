#pragma once
// FactorGraph: a container of factors addressed by stable handles. Removing a factor leaves
// its slot empty, so the handles of the others stay valid; add() fills the lowest empty slot
// before it appends one (iSAM2's findUnusedFactorSlots), so a graph whose factors come and go,
// a sliding window, holds no more slots than the most factors it ever held at once. A handle
// names its factor while that factor is in the graph: after remove() the slot may hold a
// later factor. (SparseLinearSystem keeps a linearization across systems by handle and by the
// factor's own revision stamp, so a slot taken by another factor is linearized afresh.)
#include <cstddef>
#include <functional>
#include <queue>
#include <set>
#include <vector>

#include "imgiv/core/factor.h"

namespace imgiv {

using FactorHandle = std::size_t;

class FactorGraph {
 public:
  /// Adds a factor in the lowest empty slot, or a new slot when none is empty.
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
  // The empty slots, lowest first.
  std::priority_queue<FactorHandle, std::vector<FactorHandle>, std::greater<>> free_;
};

}  // namespace imgiv
