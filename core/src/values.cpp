#include "imgiv/core/values.h"

namespace imgiv {

Values::Values(const Values& other) {
  values_.reserve(other.values_.size());
  for (const auto& [key, value] : other.values_) values_.emplace_back(key, value->clone());
  rebuildIndex();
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
    slots_.swap(copy.slots_);
    std::swap(slot_bits_, copy.slot_bits_);
  }
  return *this;
}

void Values::erase(Key key) {
  const auto it = lowerBound(key);
  if (it == values_.end() || it->first != key)
    throw ValuesError("Values::erase: key " + keyToString(key) + " does not exist");
  indexErase(key);
  values_.erase(it);
}

void Values::insert(const Values& other) {
  for (const auto& entry : other.values_)
    if (exists(entry.first))
      throw ValuesError("Values::insert: key " + keyToString(entry.first) + " already exists");
  // Both sorted by key: one merge.
  std::vector<Entry> merged;
  merged.reserve(values_.size() + other.values_.size());
  auto mine = values_.begin();
  for (const auto& [key, value] : other.values_) {
    for (; mine != values_.end() && mine->first < key; ++mine) merged.push_back(std::move(*mine));
    merged.emplace_back(key, value->clone());
  }
  for (; mine != values_.end(); ++mine) merged.push_back(std::move(*mine));
  values_ = std::move(merged);
  rebuildIndex();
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
  out.rebuildIndex();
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
  Base* variable = indexFind(key);
  if (variable == nullptr) throw ValuesError("Values: key " + keyToString(key) + " does not exist");
  return *variable;
}

void Values::rebuildIndex() {
  slot_bits_ = 4;
  while ((std::size_t{1} << slot_bits_) < 2 * values_.size()) ++slot_bits_;
  slots_.assign(std::size_t{1} << slot_bits_, Slot{});
  for (const auto& [key, value] : values_) place(key, value.get());
}

void Values::place(Key key, Base* variable) {
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = home(key);
  while (slots_[i].variable != nullptr) i = (i + 1) & mask;
  slots_[i] = Slot{key, variable};
}

void Values::indexInsert(Key key, Base* variable) {
  // values_ already holds the new entry: grow (rehashing all of it) past half full.
  if (2 * values_.size() > slots_.size())
    rebuildIndex();
  else
    place(key, variable);
}

void Values::indexAssign(Key key, Base* variable) { slots_[slotOf(key)].variable = variable; }

void Values::indexErase(Key key) {
  // Backward-shift deletion: the entries after the freed slot that may not stay (their home is
  // not cyclically in (free, j]) move into it, so that no probe sequence is broken.
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = slotOf(key);
  for (std::size_t j = (i + 1) & mask; slots_[j].variable != nullptr; j = (j + 1) & mask) {
    const std::size_t k = home(slots_[j].key);
    const bool stays = (i <= j) ? (i < k && k <= j) : (i < k || k <= j);
    if (stays) continue;
    slots_[i] = slots_[j];
    i = j;
  }
  slots_[i] = Slot{};
}

}  // namespace imgiv
