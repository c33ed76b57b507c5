// Counterfactual explanations: the smallest changes of an observation that change a student's
// action, per feature and overall, for decision trees (exact, from the leaves' boxes) and
// logistic regressions (closed form, checked on float32 observations).
//
// Rules shared by every function here:
// - Observations are float32 and every new value offered is a finite float32, the value "just
//   across" the decision boundary as a float32 observation would hold it.
// - Scale: feature_std[j] > 0 is feature j's unit of change (its standard deviation in the
//   training data, DatasetOf::FeatureStd); scaled_change = |change| / feature_std[j]. An empty
//   feature_std means 1 for every feature; an entry of 0 (a feature constant in training) also
//   means 1, so that feature's changes count in raw units. Negative, NaN or infinite entries are
//   refused.
// - Observation space: a changed feature's new value lies within the registry's bounds
//   [low, high] (where they are finite); a change that would need a value outside them is not
//   offered. Features left unchanged keep their values, in bounds or not.
// - Errors: InvalidArgumentError naming the problem for an observation of the wrong length or
//   with a non-finite value, and for a bad feature_std; InvalidArgumentError for an unregistered
//   env.
#ifndef XRL_CORE_EXPLAIN_COUNTERFACTUAL_H_
#define XRL_CORE_EXPLAIN_COUNTERFACTUAL_H_

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/policy.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"

namespace xrl::explain {

// A change of one feature and the action it leads to.
struct Counterfactual {
  int feature = 0;
  std::string name;            // the registry's feature name
  double value = 0.0;          // the new (float32) value
  double change = 0.0;         // value - the observation's value
  double scaled_change = 0.0;  // |change| / feature_std[feature]
  int action = 0;              // the action the new observation gets
  std::string action_name;
};

// The nearest observation (scaled L-infinity distance) that gets another action.
struct NearestCounterfactual {
  std::vector<float> observation;  // the whole new observation
  double distance = 0.0;           // max_j |observation[j] - obs[j]| / feature_std[j]
  int action = 0;                  // its action
  std::string action_name;
  std::vector<Counterfactual> changes;  // the features it changes, ascending feature index
};

struct Counterfactuals {
  int action = 0;  // the observation's own action
  std::string action_name;
  std::vector<double> feature_std;  // the scale used, after the empty/0 -> 1 rule
  // At most one per feature: the smallest single-feature change that changes the action; ascending
  // scaled_change, ties to the lower feature index. Features that cannot change it are absent.
  std::vector<Counterfactual> per_feature;
  // Unset when no observation (of the space, see the rules above) gets another action.
  std::optional<NearestCounterfactual> nearest;
};

// Exact for a tree. per_feature: for feature j, among the leaves of another action whose boxes
// hold the observation's other features, the nearest float32 value of j inside one (crossing a
// `x <= t` split rightwards gives the smallest float32 > t, leftwards the largest float32 <= t);
// an increase and a decrease of equal size: the decrease. nearest: the leaf box of another action
// at the smallest scaled L-infinity distance, the observation moved into it feature by feature
// (each changed feature by its smallest change); ties to the smaller sum of scaled changes,
// then the lower leaf node index.
absl::StatusOr<Counterfactuals> TreeCounterfactuals(const students::DecisionTree& tree,
                                                    std::span<const float> obs,
                                                    std::span<const double> feature_std = {});

// Closed form for a logistic regression (standardisation accounted for): the action changes
// where the current argmax logit meets another class's. per_feature: the nearest such crossing
// along feature j (features whose weight differences to the current class are all 0 are absent;
// an increase and a decrease of equal size: the decrease). nearest: per other class the exact
// scaled L-infinity distance to its boundary (|margin| / sum_j |w_j| * std_j without bounds; with
// bounds the features that reach theirs stop there; features observed outside the space are
// held fixed), the smallest taken, ties to the lower class. Every returned point is checked with
// Act() and nudged across the boundary by float32 steps (at most 64), so values and distances are
// those of float32 points that do switch, within a few float32 steps of the exact real-valued ones.
absl::StatusOr<Counterfactuals> LinearCounterfactuals(const students::LogisticRegression& model,
                                                      std::span<const float> obs,
                                                      std::span<const double> feature_std = {});

// Dispatches on the policy's type; UnimplementedError for other policies (e.g. a PPO teacher).
absl::StatusOr<Counterfactuals> FindCounterfactuals(const rl::Policy& policy,
                                                    std::span<const float> obs,
                                                    std::span<const double> feature_std = {});

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_COUNTERFACTUAL_H_
