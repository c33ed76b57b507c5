#include "core/students/feature_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>
#include <vector>

namespace xrl::students {
namespace {

// The features one node returns, marking those in `constant` as constant.
std::vector<int> Visit(FeatureOrder& order, const std::set<int>& constant = {}) {
  std::vector<int> seen;
  for (int f = order.Next(); f >= 0; f = order.Next()) {
    seen.push_back(f);
    if (constant.count(f)) order.MarkConstant();
  }
  return seen;
}

// Without constants a node's order is a Fisher-Yates shuffle run from the end of the previous
// node's permutation: pick j = rand_int(0, i) among the first i, move it to position i - 1.
TEST(FeatureOrderTest, NodesWithoutConstantsAreFisherYatesShufflesOfOnePermutation) {
  for (int d : {1, 2, 5, 9}) {
    SCOPED_TRACE(d);
    const random::SklearnRandR start = random::SklearnRandR::ForRandomState(2026);
    FeatureOrder order(d, start);
    random::SklearnRandR rng = start;
    std::vector<int> perm(d);
    std::iota(perm.begin(), perm.end(), 0);
    for (int node = 0; node < 4; ++node) {
      std::vector<int> expected;
      for (int i = d; i > 0; --i) {
        const int j = static_cast<int>(rng.RandInt(0, i));
        expected.push_back(perm[j]);
        std::swap(perm[i - 1], perm[j]);
      }
      order.BeginNode(0);
      EXPECT_EQ(Visit(order), expected) << "node " << node;
      EXPECT_EQ(order.EndNode(), 0);
      EXPECT_EQ(order.rng(), rng);  // one draw per feature
    }
  }
}

// random_state=0 seeds the splitter with 209652396, whose first output is 1215658777 (numpy and
// scikit-learn, golden/sklearn_rng_vectors.json); 1215658777 % 3 = 1.
TEST(FeatureOrderTest, RandomStateZeroFirstDrawsFeatureOneOfThree) {
  FeatureOrder order(3, 0u);
  order.BeginNode(0);
  EXPECT_EQ(order.Next(), 1);
}

// Features found constant at a node are never returned in its subtree (nodes taken depth
// first, as scikit-learn builds), every other feature is returned exactly once per node, and the
// count handed to children grows by the ones found.
TEST(FeatureOrderTest, ConstantsFoundAreSkippedInTheSubtree) {
  auto sorted = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  FeatureOrder order(6, 7u);
  order.BeginNode(0);  // the root finds 2 and 4 constant
  EXPECT_EQ(sorted(Visit(order, {2, 4})), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  const int known = order.EndNode();
  EXPECT_EQ(known, 2);
  order.BeginNode(known);  // its left child finds 5 constant too
  EXPECT_EQ(sorted(Visit(order, {5})), (std::vector<int>{0, 1, 3, 5}));
  const int below = order.EndNode();
  EXPECT_EQ(below, 3);
  for (int child = 0; child < 2; ++child) {  // the left child's children
    order.BeginNode(below);
    EXPECT_EQ(sorted(Visit(order)), (std::vector<int>{0, 1, 3})) << child;
    EXPECT_EQ(order.EndNode(), 3);
  }
  order.BeginNode(known);  // the root's right child: 5 is a candidate again
  EXPECT_EQ(sorted(Visit(order)), (std::vector<int>{0, 1, 3, 5}));
  EXPECT_EQ(order.EndNode(), 2);
}

// When every feature is known constant, nothing is drawn.
TEST(FeatureOrderTest, AllKnownConstantDrawsNothing) {
  FeatureOrder order(3, 1u);
  order.BeginNode(0);
  Visit(order, {0, 1, 2});
  EXPECT_EQ(order.EndNode(), 3);
  const random::SklearnRandR before = order.rng();
  order.BeginNode(3);
  EXPECT_EQ(order.Next(), -1);
  EXPECT_EQ(order.EndNode(), 3);
  EXPECT_EQ(order.rng(), before);
}

TEST(FeatureOrderTest, SameRandomStateSameOrder) {
  FeatureOrder a(8, 42u), b(8, 42u), c(8, 43u);
  std::vector<int> va, vb, vc;
  for (int node = 0; node < 3; ++node) {
    a.BeginNode(0);
    b.BeginNode(0);
    c.BeginNode(0);
    for (int f : Visit(a)) va.push_back(f);
    for (int f : Visit(b)) vb.push_back(f);
    for (int f : Visit(c)) vc.push_back(f);
    a.EndNode();
    b.EndNode();
    c.EndNode();
  }
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vc);
}

}  // namespace
}  // namespace xrl::students
