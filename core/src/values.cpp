#include "imgiv/core/values.h"

namespace imgiv {

Values::Values(const Values& other) {
  values_.reserve(other.values_.size());
  for (const auto& [key, value] : other.values_) values_.emplace_back(key, value->clone());
}

Values& Values::operator=(const Values& other) {
  if (this != &other) {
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
