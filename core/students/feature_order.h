// The order in which scikit-learn 1.2's BestSplitter tries the features of each node
// (sklearn/tree/_splitter.pyx, max_features = all features): Fisher-Yates draws without
// replacement from the splitter's generator, features that an ancestor found constant drawn but
// never evaluated, features found constant here remembered for the node's subtree. The best
// split is the first strictly better one in this order, so the order decides ties between equally
// good features. The permutation persists from node to node, so the nodes must be searched in
// scikit-learn's order (depth first, left child first) by one FeatureOrder per fit.
//
// Per node:
//   order.BeginNode(known_constants);               // 0 at the root
//   for (int f = order.Next(); f >= 0; f = order.Next()) {
//     if (feature f is constant over the node's rows) { order.MarkConstant(); continue; }
//     ... evaluate the splits on f ...
//   }
//   const int for_children = order.EndNode();        // the children's known_constants
#ifndef XRL_CORE_STUDENTS_FEATURE_ORDER_H_
#define XRL_CORE_STUDENTS_FEATURE_ORDER_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "core/random/sklearn_rand_r.h"

namespace xrl::students {

// The range scikit-learn accepts for an integer random_state, 0..4294967295 (numpy's
// RandomState seeds): InvalidArgumentError naming random_state otherwise.
absl::Status ValidateRandomState(int64_t random_state);

class FeatureOrder {
 public:
  // The order of DecisionTree{Classifier,Regressor}(random_state=random_state) fitted to
  // `num_features` features (> 0).
  FeatureOrder(int num_features, uint32_t random_state);
  // The same with the splitter's generator given directly.
  FeatureOrder(int num_features, random::SklearnRandR rng);

  // Starts a node's search. `known_constants`: the value EndNode returned for its parent (0 for
  // the root), i.e. how many features are constant on an ancestor's rows. Nodes must come in
  // depth-first order, a node's subtree before its next sibling, each search ended before the
  // next begins.
  void BeginNode(int known_constants);
  // The next feature to evaluate, or -1 when the node's search is over. A feature returned is
  // taken as non-constant unless MarkConstant() is called before the next Next().
  int Next();
  // The feature Next() returned last is constant over the node's rows (scikit-learn: max <= min
  // + 1e-7 in float32): it is not evaluated, and is known constant in this node's subtree.
  void MarkConstant();
  // Ends the node's search; returns the known_constants for its children.
  int EndNode();

  const random::SklearnRandR& rng() const { return rng_; }

 private:
  void SettlePending();

  random::SklearnRandR rng_;
  const int num_features_;
  // Invariant (scikit-learn's): during a node's search, features_ holds
  // [0, drawn_constants_): known constants already drawn; [drawn_constants_, known_constants_):
  // known constants not drawn yet; [known_constants_, total_constants_): found constant here;
  // [total_constants_, f_i_): not drawn yet; [f_i_, num_features_): drawn and evaluated.
  std::vector<int> features_;
  // constant_features_[0, known) is the order in which the current node's known constants were
  // found; BeginNode/EndNode restore features_'s prefix from it.
  std::vector<int> constant_features_;
  int f_i_ = 0;
  int visited_ = 0;
  int found_constants_ = 0;
  int drawn_constants_ = 0;
  int known_constants_ = 0;
  int total_constants_ = 0;
  int pending_ = -1;  // position in features_ of the feature Next() returned last, or -1
};

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_FEATURE_ORDER_H_
