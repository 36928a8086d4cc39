#pragma once
// Values: typed variables by key, as GTSAM's Values. Copying a Values copies the variables.
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/key.h"
#include "imgiv/core/manifold_traits.h"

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
    if (!values_.emplace(key, std::make_unique<Generic<T>>(value)).second)
      throw ValuesError("Values::insert: key " + keyToString(key) + " already exists");
  }
  /// Insert or overwrite.
  template <class T>
  void insertOrAssign(Key key, const T& value) {
    values_[key] = std::make_unique<Generic<T>>(value);
  }
  template <class T>
  void update(Key key, const T& value) {
    typed<T>(key, "update") = value;
  }
  template <class T>
  const T& at(Key key) const {
    return const_cast<Values*>(this)->typed<T>(key, "at");
  }

  bool exists(Key key) const { return values_.count(key) != 0; }
  void erase(Key key);
  std::size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  /// Tangent dimension of the variable at key.
  int dim(Key key) const { return find(key).dim(); }
  /// Keys in increasing order.
  std::vector<Key> keys() const;

  /// x ← x ⊕ delta for one variable; delta has dim(key) entries.
  void retractInPlace(Key key, const double* delta) { find(key).retract(delta); }
  /// The tangent vector from this value of key to the other's: this ⊕ d = other.
  Eigen::VectorXd localCoordinates(Key key, const Values& other) const;

 private:
  struct Base {
    virtual ~Base() = default;
    virtual int dim() const = 0;
    virtual void retract(const double* delta) = 0;
    virtual void local(const Base& other, double* out) const = 0;
    virtual std::unique_ptr<Base> clone() const = 0;
  };
  template <class T>
  struct Generic final : Base {
    explicit Generic(const T& v) : value(v) {}
    int dim() const override { return ManifoldTraits<T>::kDim; }
    void retract(const double* delta) override { value = ManifoldTraits<T>::retract(value, delta); }
    void local(const Base& other, double* out) const override {
      ManifoldTraits<T>::local(value, static_cast<const Generic&>(other).value, out);
    }
    std::unique_ptr<Base> clone() const override { return std::make_unique<Generic>(value); }
    T value;
  };

  Base& find(Key key) const;
  template <class T>
  T& typed(Key key, const char* what) {
    Base& base = find(key);
    auto* generic = dynamic_cast<Generic<T>*>(&base);
    if (generic == nullptr)
      throw ValuesError(std::string("Values::") + what + ": key " + keyToString(key) +
                        " does not hold a " + typeid(T).name());
    return generic->value;
  }

  std::map<Key, std::unique_ptr<Base>> values_;
};

}  // namespace imgiv
