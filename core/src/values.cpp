#include "imgiv/core/values.h"

namespace imgiv {

Values::Values(const Values& other) {
  values_.reserve(other.values_.size());
  for (const auto& [key, value] : other.values_) values_.emplace_back(key, value->clone());
}

Values& Values::operator=(const Values& other) {
  if (this == &other) return *this;
  // The same keys with the same types (an optimizer's trial point, assigned every iteration):
  // the values are copied into the variables already held, without a clone (an allocation)
  // per variable.
  bool same_layout = values_.size() == other.values_.size();
  for (std::size_t i = 0; same_layout && i < values_.size(); ++i)
    same_layout = values_[i].first == other.values_[i].first &&
                  typeid(*values_[i].second) == typeid(*other.values_[i].second);
  if (same_layout) {
    for (std::size_t i = 0; i < values_.size(); ++i) values_[i].second->assign(*other.values_[i].second);
  } else {
    Values copy(other);
    values_.swap(copy.values_);
  }
  return *this;
}

void Values::erase(Key key) {
  const auto it = lowerBound(key);
  if (it == values_.end() || it->first != key)
    throw ValuesError("Values::erase: key " + keyToString(key) + " does not exist");
  values_.erase(it);
}

std::vector<Key> Values::keys() const {
  std::vector<Key> keys;
  keys.reserve(values_.size());
  for (const auto& entry : values_) keys.push_back(entry.first);
  return keys;
}

Values Values::subset(const std::vector<Key>& keys) const {
  std::vector<Key> sorted(keys);
  std::sort(sorted.begin(), sorted.end());
  Values out;
  out.values_.reserve(sorted.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (i > 0 && sorted[i] == sorted[i - 1])
      throw ValuesError("Values::subset: key " + keyToString(sorted[i]) + " listed twice");
    out.values_.emplace_back(sorted[i], find(sorted[i]).clone());
  }
  return out;
}

Eigen::VectorXd Values::localCoordinates(Key key, const Values& other) const {
  const Base& mine = find(key);
  const Base& theirs = other.find(key);
  if (typeid(mine) != typeid(theirs))
    throw ValuesError("Values::localCoordinates: key " + keyToString(key) + " has different types");
  Eigen::VectorXd d(mine.dim());
  mine.local(theirs, d.data());
  return d;
}

Values::Base& Values::find(Key key) const {
  const auto it = lowerBound(key);
  if (it == values_.end() || it->first != key) throw ValuesError("Values: key " + keyToString(key) + " does not exist");
  return *it->second;
}

}  // namespace imgiv
