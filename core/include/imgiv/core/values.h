#pragma once
// Values: typed variables by key, as GTSAM's Values. Copying a Values copies the variables.
// Held in a vector sorted by key (iteration in key order; inserts and erases move the entries
// after them), with a hash index beside it for the look-ups: every factor looks its keys up at
// each linearization and cost evaluation (a std::map's pointer chase was 9 % of a Gauss-Newton
// iteration, the binary search still 6 % of the estimator's keyframe).
#include <algorithm>
#include <memory>
#include <utility>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/key.h"
#include "imgiv/core/manifold_traits.h"
#include "imgiv/core/revision.h"

namespace imgiv {

/// Thrown on a missing key, a duplicate insert or a type mismatch; the message names the key.
class ValuesError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Values {
 public:
  Values() = default;
  Values(const Values& other);
  Values& operator=(const Values& other);
  Values(Values&&) noexcept = default;
  Values& operator=(Values&&) noexcept = default;

  template <class T>
  void insert(Key key, const T& value) {
    const auto it = lowerBound(key);
    if (it != values_.end() && it->first == key)
      throw ValuesError("Values::insert: key " + keyToString(key) + " already exists");
    indexInsert(key, values_.emplace(it, key, std::make_unique<Generic<T>>(value))->second.get());
  }
  /// Insert or overwrite.
  template <class T>
  void insertOrAssign(Key key, const T& value) {
    const auto it = lowerBound(key);
    if (it != values_.end() && it->first == key) {
      it->second = std::make_unique<Generic<T>>(value);
      indexAssign(key, it->second.get());
    } else {
      indexInsert(key, values_.emplace(it, key, std::make_unique<Generic<T>>(value))->second.get());
    }
  }
  template <class T>
  void update(Key key, const T& value) {
    typed<T>(key, "update") = value;
    find(key).revision = newRevision();
  }
  template <class T>
  const T& at(Key key) const {
    return const_cast<Values*>(this)->typed<T>(key, "at");
  }

  /// Inserts every variable of other (with its stamp), as GTSAM's Values::insert(Values);
  /// throws ValuesError, inserting none, when a key of other already exists here.
  void insert(const Values& other);

  bool exists(Key key) const { return indexFind(key) != nullptr; }
  void erase(Key key);
  std::size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  /// Tangent dimension of the variable at key.
  int dim(Key key) const { return find(key).dim(); }
  /// Keys in increasing order.
  std::vector<Key> keys() const;
  /// A copy of the variables of the given keys only (any order, each once); throws
  /// ValuesError for a key that does not exist.
  Values subset(const std::vector<Key>& keys) const;

  /// x ← x ⊕ delta for one variable; delta has dim(key) entries.
  void retractInPlace(Key key, const double* delta) { find(key).retract(delta); }
  /// The stamp of the variable's present content (revision.h): renewed by insert,
  /// insertOrAssign, update and retractInPlace, kept by copies and assignments, so that two
  /// variables (of any Values) with the same stamp hold the same value. Throws ValuesError
  /// for a missing key.
  Revision revision(Key key) const { return find(key).revision; }
  /// The tangent vector from this value of key to the other's: this ⊕ d = other.
  Eigen::VectorXd localCoordinates(Key key, const Values& other) const;

 private:
  struct Base {
    virtual ~Base() = default;
    Revision revision = newRevision();
    virtual int dim() const = 0;
    virtual void retract(const double* delta) = 0;
    virtual void local(const Base& other, double* out) const = 0;
    virtual std::unique_ptr<Base> clone() const = 0;
    virtual void assign(const Base& other) = 0;  // same type (checked by the caller)
  };
  template <class T>
  struct Generic final : Base {
    explicit Generic(const T& v) : value(v) {}
    int dim() const override { return ManifoldTraits<T>::kDim; }
    void retract(const double* delta) override {
      value = ManifoldTraits<T>::retract(value, delta);
      revision = newRevision();
    }
    void local(const Base& other, double* out) const override {
      ManifoldTraits<T>::local(value, static_cast<const Generic&>(other).value, out);
    }
    std::unique_ptr<Base> clone() const override {
      auto copy = std::make_unique<Generic>(value);
      copy->revision = revision;
      return copy;
    }
    void assign(const Base& other) override {
      value = static_cast<const Generic&>(other).value;
      revision = other.revision;
    }
    T value;
  };

  using Entry = std::pair<Key, std::unique_ptr<Base>>;
  std::vector<Entry>::iterator lowerBound(Key key) {
    return std::lower_bound(values_.begin(), values_.end(), key, [](const Entry& e, Key k) { return e.first < k; });
  }
  std::vector<Entry>::const_iterator lowerBound(Key key) const {
    return std::lower_bound(values_.begin(), values_.end(), key, [](const Entry& e, Key k) { return e.first < k; });
  }
  Base& find(Key key) const;
  template <class T>
  T& typed(Key key, const char* what) {
    Base& base = find(key);
    // Generic<T> is final: the exact type test is the dynamic_cast, without its hierarchy walk.
    if (typeid(base) != typeid(Generic<T>))
      throw ValuesError(std::string("Values::") + what + ": key " + keyToString(key) +
                        " does not hold a " + typeid(T).name());
    return static_cast<Generic<T>&>(base).value;
  }

  std::vector<Entry> values_;  // sorted by key, keys unique

  // The hash index: open addressing with linear probing over slots_ (a power of two, at least
  // twice size(), or empty); a slot without a variable is free. The variables live behind
  // unique_ptrs, so their addresses survive the vector's moves.
  struct Slot {
    Key key = 0;
    Base* variable = nullptr;
  };
  std::vector<Slot> slots_;
  int slot_bits_ = 0;
  std::size_t home(Key key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - slot_bits_));
  }
  /// The slot holding key, slots_.size() when none does.
  std::size_t slotOf(Key key) const {
    if (slots_.empty()) return 0;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = home(key);; i = (i + 1) & mask) {
      const Slot& s = slots_[i];
      if (s.variable == nullptr) return slots_.size();
      if (s.key == key) return i;
    }
  }
  Base* indexFind(Key key) const {
    const std::size_t i = slotOf(key);
    return i < slots_.size() ? slots_[i].variable : nullptr;
  }
  /// Puts key into the first free slot of its probe sequence (there is one: at most half full).
  void place(Key key, Base* variable);
  void indexInsert(Key key, Base* variable);
  void indexAssign(Key key, Base* variable);
  void indexErase(Key key);
  void rebuildIndex();
};

}  // namespace imgiv
