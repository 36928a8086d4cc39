#include "imgiv/core/factor_graph.h"

#include <stdexcept>
#include <string>

namespace imgiv {

FactorHandle FactorGraph::add(Factor::shared_ptr factor) {
  if (!factor) throw std::invalid_argument("FactorGraph::add: null factor");
  ++count_;
  if (!free_.empty()) {
    const FactorHandle h = free_.top();
    free_.pop();
    factors_[h] = std::move(factor);
    return h;
  }
  factors_.push_back(std::move(factor));
  return factors_.size() - 1;
}

void FactorGraph::remove(FactorHandle handle) {
  if (!contains(handle))
    throw std::out_of_range("FactorGraph::remove: handle " + std::to_string(handle) +
                            " holds no factor");
  factors_[handle].reset();
  free_.push(handle);
  --count_;
}

const Factor::shared_ptr& FactorGraph::at(FactorHandle handle) const {
  if (!contains(handle))
    throw std::out_of_range("FactorGraph::at: handle " + std::to_string(handle) + " holds no factor");
  return factors_[handle];
}

std::vector<FactorHandle> FactorGraph::handles() const {
  std::vector<FactorHandle> out;
  out.reserve(count_);
  for (FactorHandle h = 0; h < factors_.size(); ++h)
    if (factors_[h]) out.push_back(h);
  return out;
}

std::set<Key> FactorGraph::keys() const {
  std::set<Key> keys;
  for (const auto& f : factors_)
    if (f) keys.insert(f->keys().begin(), f->keys().end());
  return keys;
}

double FactorGraph::error(const Values& values) const {
  double total = 0.0;
  for (const auto& f : factors_)
    if (f) total += f->error(values);
  return total;
}

int FactorGraph::rows() const {
  int rows = 0;
  for (const auto& f : factors_)
    if (f) rows += f->dim();
  return rows;
}

}  // namespace imgiv
