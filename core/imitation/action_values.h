// Estimates of a teacher's action values Q(s, a), for weighting imitation samples by how much the
// action matters (VIPER). Our environments can be copied and set to a state, so every action can
// be tried from the very state the student saw.
#ifndef XRL_CORE_IMITATION_ACTION_VALUES_H_
#define XRL_CORE_IMITATION_ACTION_VALUES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/env.h"
#include "core/eval/action_kind.h"
#include "core/rl/action_space.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/policy.h"

namespace xrl::imitation {

enum class QEstimator {
  // One-step look-ahead with the teacher's critic: Q(s, a) = r + gamma * V(s'), with no bootstrap
  // when the step terminates (a time-limit truncation still bootstraps: it is not part of the
  // task). Needs a policy with StateValue (a PPO teacher). One step per action.
  kCritic,
  // Rollouts: take a, then follow the teacher greedily for `horizon` steps, summing discounted
  // rewards; bootstrap with gamma^(horizon+1) * V(s_end) when the teacher has a critic and the
  // rollout neither terminated nor hit the time limit. (1 + horizon) steps per action.
  kRollout,
};

struct ActionValueOptions {
  QEstimator estimator = QEstimator::kCritic;
  // Discount, (0, 1]; use the teacher's own (PpoConfig::gamma).
  double gamma = 0.99;
  // kRollout only: teacher steps after the first action, 1..10000.
  int horizon = 20;

  absl::Status Validate() const;
  bool operator==(const ActionValueOptions&) const = default;
};

// "critic" / "rollout"; InvalidArgumentError naming the allowed values.
absl::StatusOr<QEstimator> ParseQEstimator(const std::string& name);
const char* QEstimatorName(QEstimator estimator);

// Q(s, a) for every action, in raw reward units, where s is `env`'s current state (`env` itself is
// not stepped: each action runs on a Clone()). FailedPreconditionError if kCritic is asked of a
// policy without a critic.
absl::StatusOr<std::vector<double>> ActionValues(const envs::Env& env, const rl::Policy& teacher,
                                                 const ActionValueOptions& options);

// The same for a continuous-action teacher, for each of `actions` (each env.action_dim() values;
// the rollout estimator follows the teacher's deterministic action).
absl::StatusOr<std::vector<double>> ContinuousActionValues(
    const envs::Env& env, const rl::ContinuousPolicy& teacher,
    const std::vector<std::vector<float>>& actions, const ActionValueOptions& options);

// The actions VIPER compares in a state of a continuous-action environment, since max_a Q cannot
// be enumerated: the teacher's own action, and per dimension a grid of `grid` (>= 2) evenly
// spaced values from the lower to the upper bound with the other dimensions at the teacher's
// action (infinite bounds are replaced by the teacher's action +/- 1). 1 + dims * grid actions.
std::vector<std::vector<float>> CandidateActions(const envs::BoxSpace& box,
                                                 std::span<const float> teacher_action,
                                                 int grid = 5);

// max_a Q(s, a) - min_a Q(s, a): how much choosing the wrong action can cost in this state.
double ActionGap(const std::vector<double>& q);

// VIPER's weight of `env`'s current state, where the teacher's action is `teacher_action`: the
// ActionGap over every action (Discrete) or over CandidateActions around `teacher_action` (Box).
template <rl::ActionSpace Space>
absl::StatusOr<double> StateWeight(const envs::Env& env, const typename Space::Policy& teacher,
                                   eval::ActionOf<Space> teacher_action,
                                   const ActionValueOptions& options);

}  // namespace xrl::imitation

#endif  // XRL_CORE_IMITATION_ACTION_VALUES_H_
