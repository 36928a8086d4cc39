// FactorGraph handles, Values bookkeeping and their error messages.
#include <algorithm>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "core_test_problems.h"
#include "imgiv/core/factor_graph.h"
#include "imgiv/core/values.h"

using namespace imgiv;
using namespace imgiv::testing;
using symbol_shorthand::L;
using symbol_shorthand::X;

TEST(Key, SymbolsPrintAndRoundTrip) {
  EXPECT_EQ(keyToString(X(3)), "x3");
  EXPECT_EQ(keyToString(L(17)), "l17");
  EXPECT_EQ(symbolChr(L(17)), 'l');
  EXPECT_EQ(symbolIndex(L(17)), 17u);
  EXPECT_NE(X(1), L(1));
}

TEST(FactorGraph, RemoveKeepsOtherHandlesValid) {
  FactorGraph graph;
  std::vector<FactorHandle> h;
  for (int i = 0; i < 4; ++i)
    h.push_back(graph.emplace<LinearFactor>(std::vector<Key>{X(i)}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(1, 1)},
                                            Eigen::VectorXd::Constant(1, i), NoiseModel::Isotropic(1, 1.0)));
  graph.remove(h[1]);
  EXPECT_EQ(graph.size(), 3u);
  EXPECT_FALSE(graph.contains(h[1]));
  EXPECT_TRUE(graph.contains(h[2]));
  EXPECT_EQ(graph.at(h[3])->keys()[0], X(3));
  EXPECT_THROW(graph.remove(h[1]), std::out_of_range);
  EXPECT_EQ(graph.handles(), (std::vector<FactorHandle>{h[0], h[2], h[3]}));
  EXPECT_EQ(graph.keys(), (std::set<Key>{X(0), X(2), X(3)}));
  EXPECT_EQ(graph.rows(), 3);
}

TEST(FactorGraph, AddFillsTheLowestEmptySlotFirst) {
  FactorGraph graph;
  auto factor = [](int i) {
    return std::make_shared<LinearFactor>(std::vector<Key>{X(i)}, std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(1, 1)},
                                          Eigen::VectorXd::Constant(1, i), NoiseModel::Isotropic(1, 1.0));
  };
  for (int i = 0; i < 5; ++i) graph.add(factor(i));
  graph.remove(3);
  graph.remove(1);
  EXPECT_EQ(graph.add(factor(10)), 1u);
  EXPECT_EQ(graph.add(factor(11)), 3u);
  EXPECT_EQ(graph.add(factor(12)), 5u);  // none empty: a new slot
  EXPECT_EQ(graph.capacity(), 6u);
  EXPECT_EQ(graph.size(), 6u);
  EXPECT_EQ(graph.at(1)->keys()[0], X(10));
  EXPECT_EQ(graph.at(3)->keys()[0], X(11));
  // A sliding use: as many removals as additions keeps the slots.
  for (int i = 0; i < 100; ++i) {
    graph.remove(static_cast<FactorHandle>(i % 6));
    graph.add(factor(20 + i));
  }
  EXPECT_EQ(graph.capacity(), 6u);
}

TEST(Values, TypedAccessAndClearErrors) {
  Values v;
  v.insert(X(0), Eigen::Vector3d(1, 2, 3));
  v.insert(X(1), Rot3::Exp(Eigen::Vector3d(0.1, 0, 0)));
  EXPECT_EQ(v.dim(X(0)), 3);
  EXPECT_EQ(v.dim(X(1)), 3);
  EXPECT_THROW(v.insert(X(0), Eigen::Vector3d::Zero().eval()), ValuesError);
  try {
    v.at<Rot3>(X(0));
    FAIL();
  } catch (const ValuesError& e) {
    EXPECT_NE(std::string(e.what()).find("x0"), std::string::npos);
  }
  try {
    v.at<Rot3>(X(7));
    FAIL();
  } catch (const ValuesError& e) {
    EXPECT_NE(std::string(e.what()).find("x7"), std::string::npos);
  }
  Values copy = v;
  const double d[3] = {0.5, 0, 0};
  copy.retractInPlace(X(0), d);
  EXPECT_DOUBLE_EQ(v.at<Eigen::Vector3d>(X(0)).x(), 1.0);  // deep copy
  EXPECT_DOUBLE_EQ(copy.at<Eigen::Vector3d>(X(0)).x(), 1.5);
  EXPECT_NEAR(v.localCoordinates(X(0), copy)[0], 0.5, 1e-15);
  v.erase(X(1));
  EXPECT_FALSE(v.exists(X(1)));
  EXPECT_THROW(v.erase(X(1)), ValuesError);
}

// The sorted-vector storage: keys inserted out of order come back sorted, lookups find every
// key after inserts and erases in the middle, insertOrAssign overwrites (also with another
// type), and a copy is independent of the original.
TEST(Values, SortedStorageAfterInsertsAndErases) {
  Values v;
  std::vector<Key> expected;
  for (int i : {7, 2, 9, 0, 5, 3, 8, 1, 6, 4}) {
    v.insert(Symbol('x', i), static_cast<double>(i));
    v.insert(Symbol('a', i), Eigen::Vector2d(i, -i).eval());
    expected.push_back(Symbol('x', i));
    expected.push_back(Symbol('a', i));
  }
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(v.keys(), expected);
  v.erase(Symbol('x', 5));
  v.erase(Symbol('a', 0));
  EXPECT_FALSE(v.exists(Symbol('x', 5)));
  EXPECT_FALSE(v.exists(Symbol('a', 0)));
  EXPECT_EQ(v.size(), 18u);
  for (int i = 0; i < 10; ++i) {
    if (i != 5) {
      EXPECT_EQ(v.at<double>(Symbol('x', i)), i);
    }
    if (i != 0) {
      EXPECT_EQ(v.at<Eigen::Vector2d>(Symbol('a', i)), Eigen::Vector2d(i, -i));
    }
  }
  const Values copy = v;
  v.insertOrAssign(Symbol('x', 3), 30.0);
  v.insertOrAssign(Symbol('x', 5), 50.0);
  v.insertOrAssign(Symbol('a', 1), 10.0);  // another type under the same key
  EXPECT_EQ(v.at<double>(Symbol('x', 3)), 30.0);
  EXPECT_EQ(v.at<double>(Symbol('x', 5)), 50.0);
  EXPECT_EQ(v.at<double>(Symbol('a', 1)), 10.0);
  EXPECT_THROW(v.at<Eigen::Vector2d>(Symbol('a', 1)), ValuesError);
  EXPECT_EQ(v.size(), 19u);
  EXPECT_EQ(copy.at<double>(Symbol('x', 3)), 3.0);
  EXPECT_FALSE(copy.exists(Symbol('x', 5)));
  EXPECT_EQ(copy.at<Eigen::Vector2d>(Symbol('a', 1)), Eigen::Vector2d(1, -1));
  std::vector<Key> keys = v.keys();
  EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
}

TEST(Values, InsertingAnotherValuesMergesItWithItsStampsOrNothing) {
  Values v, more;
  for (int i : {0, 2, 4}) v.insert(X(i), static_cast<double>(i));
  for (int i : {1, 3, 5}) more.insert(X(i), static_cast<double>(i));
  more.insert(L(0), Eigen::Vector2d(1.0, 2.0).eval());
  v.insert(more);
  EXPECT_EQ(v.keys(), (std::vector<Key>{L(0), X(0), X(1), X(2), X(3), X(4), X(5)}));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(v.at<double>(X(i)), i);
  EXPECT_EQ(v.at<Eigen::Vector2d>(L(0)), Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(v.revision(X(3)), more.revision(X(3)));  // the same content, the same stamp
  // A key already present: nothing is inserted.
  Values clash;
  clash.insert(X(9), 9.0);
  clash.insert(X(2), 20.0);
  EXPECT_THROW(v.insert(clash), ValuesError);
  EXPECT_FALSE(v.exists(X(9)));
  EXPECT_EQ(v.at<double>(X(2)), 2.0);
}

// Assignment copies into the variables already held when the keys and types are the same, and
// falls back to a fresh copy otherwise; either way the two stay independent.
TEST(Values, AssignmentReusesOrReplacesTheVariables) {
  Values a, b;
  for (int i = 0; i < 5; ++i) {
    a.insert(Symbol('x', i), static_cast<double>(i));
    a.insert(Symbol('r', i), Rot3::Exp(Eigen::Vector3d(0.1 * i, 0.0, 0.2)));
    b.insert(Symbol('x', i), -1.0);
    b.insert(Symbol('r', i), Rot3::Identity());
  }
  b = a;  // same layout
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(b.at<double>(Symbol('x', i)), i);
    EXPECT_TRUE(b.at<Rot3>(Symbol('r', i)).matrix().isApprox(a.at<Rot3>(Symbol('r', i)).matrix(), 0.0));
  }
  b.update(Symbol('x', 2), 20.0);
  EXPECT_EQ(a.at<double>(Symbol('x', 2)), 2.0);

  Values c;
  c.insert(Symbol('x', 0), Eigen::Vector2d(1.0, 2.0).eval());  // same key, another type
  for (int i = 1; i < 5; ++i) c.insert(Symbol('x', i), 0.0);
  for (int i = 0; i < 5; ++i) c.insert(Symbol('r', i), Rot3::Identity());
  c = a;
  EXPECT_EQ(c.at<double>(Symbol('x', 0)), 0.0);
  EXPECT_THROW(c.at<Eigen::Vector2d>(Symbol('x', 0)), ValuesError);
  Values d;
  d.insert(Symbol('y', 0), 1.0);
  d = a;  // other keys
  EXPECT_FALSE(d.exists(Symbol('y', 0)));
  EXPECT_EQ(d.keys(), a.keys());
}

TEST(Values, SubsetCopiesOnlyTheGivenKeys) {
  Values v;
  for (int i = 0; i < 6; ++i) v.insert(Symbol('x', i), static_cast<double>(i));
  Values s = v.subset({Symbol('x', 4), Symbol('x', 1)});
  EXPECT_EQ(s.keys(), (std::vector<Key>{Symbol('x', 1), Symbol('x', 4)}));
  EXPECT_EQ(s.at<double>(Symbol('x', 4)), 4.0);
  s.update(Symbol('x', 4), 40.0);
  EXPECT_EQ(v.at<double>(Symbol('x', 4)), 4.0);
  EXPECT_THROW(v.subset({Symbol('x', 9)}), ValuesError);
  EXPECT_THROW(v.subset({Symbol('x', 1), Symbol('x', 1)}), ValuesError);
}

// The hash index stays consistent with the sorted storage through inserts, erases (with the
// probe sequences that erasing shifts), overwrites with another type, copies and moves: against
// a std::map over 20 000 random operations on clustered keys (symbols of a few characters).
TEST(Values, LookUpsAgreeWithAMapThroughRandomEdits) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> op(0, 9), idx(0, 400), chr(0, 3);
  Values v;
  std::map<Key, double> ref;
  for (int n = 0; n < 20000; ++n) {
    const Key k = Symbol("abcd"[chr(rng)], static_cast<std::uint64_t>(idx(rng)));
    const int o = op(rng);
    if (o < 4) {
      if (ref.count(k)) {
        EXPECT_THROW(v.insert(k, 1.0), ValuesError);
      } else {
        v.insert(k, static_cast<double>(n));
        ref[k] = n;
      }
    } else if (o < 7) {
      if (ref.count(k)) {
        v.erase(k);
        ref.erase(k);
      } else {
        EXPECT_THROW(v.erase(k), ValuesError);
      }
    } else if (o == 7) {
      v.insertOrAssign(k, static_cast<double>(-n));
      ref[k] = -n;
    } else if (o == 8 && n % 97 == 0) {
      Values copy = v;  // copy, then move back
      v = std::move(copy);
    } else {
      ASSERT_EQ(v.exists(k), ref.count(k) == 1) << keyToString(k) << " after " << n << " operations";
      if (ref.count(k)) {
        ASSERT_EQ(v.at<double>(k), ref.at(k));
      } else {
        EXPECT_THROW(v.at<double>(k), ValuesError);
      }
    }
  }
  ASSERT_EQ(v.size(), ref.size());
  std::vector<Key> keys;
  for (const auto& [k, x] : ref) {
    keys.push_back(k);
    EXPECT_EQ(v.at<double>(k), x);
  }
  EXPECT_EQ(v.keys(), keys);
}
