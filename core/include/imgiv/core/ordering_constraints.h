#pragma once
// Constrained elimination ordering: variables are eliminated group by group in increasing
// group number (CAMD constraint sets), fill-reducing inside each group. A VIO window puts the
// landmarks in group 0 (eliminated first, the Schur complement onto the states) and the
// newest states in the last group, so that their covariance comes out of the factor cheaply.
#include <map>

#include "imgiv/core/key.h"

namespace imgiv {

struct OrderingConstraints {
  /// Group of a key; keys not listed belong to default_group.
  std::map<Key, int> groups;
  int default_group = 0;

  int groupOf(Key key) const {
    auto it = groups.find(key);
    return it == groups.end() ? default_group : it->second;
  }
  bool empty() const { return groups.empty(); }
};

}  // namespace imgiv
