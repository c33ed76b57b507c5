// Evaluation of any policy, of either action kind, over full episodes with Gymnasium-compatible
// seeds.
#ifndef XRL_CORE_EVAL_EVALUATE_H_
#define XRL_CORE_EVAL_EVALUATE_H_

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/eval/action_kind.h"
#include "core/rl/action_space.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/policy.h"
#include "core/util/cancel_token.h"

namespace xrl::eval {

struct EvalConfig {
  // Episodes to run, 1..100000; episode i is reset with seed + i.
  int episodes = 100;
  uint64_t seed = 10000;

  absl::Status Validate() const;
};

struct EvalResult {
  std::vector<double> returns;  // undiscounted, one per episode
  std::vector<int> lengths;
  double mean = 0.0;
  double std = 0.0;  // population standard deviation, as numpy's default
  double min = 0.0;
  double max = 0.0;
  // The registry's reward threshold; 0 for an environment registered without one (Pendulum-v1).
  double reward_threshold = 0.0;
  bool solved = false;  // mean >= the registry's reward threshold; false without one
};

// Called for every step with the observation the policy saw and the action it took.
template <rl::ActionSpace Space>
using StepObserverOf = std::function<void(std::span<const float> obs, ActionOf<Space> action)>;
using StepObserver = StepObserverOf<rl::Discrete>;
using ContinuousStepObserver = StepObserverOf<rl::Box>;

// Runs `policy` deterministically (its Act) in its environment until each episode terminates or
// truncates; episode i is reset with config.seed + i. The environment must be of the policy's
// kind and shapes (observation size, number of actions or action components), else
// InvalidArgumentError; so is an action the environment refuses (out of range, NaN, wrong size).
// Checks `cancel` between episodes; `on_step` (may be null) sees every decision.
template <rl::ActionSpace Space>
absl::StatusOr<EvalResult> Evaluate(const typename Space::Policy& policy, const EvalConfig& config,
                                    const util::CancelToken* cancel = nullptr,
                                    const StepObserverOf<Space>& on_step = nullptr);

// The same, the kind read from the policy's type.
inline absl::StatusOr<EvalResult> Evaluate(const rl::Policy& policy, const EvalConfig& config,
                                           const util::CancelToken* cancel = nullptr,
                                           const StepObserver& on_step = nullptr) {
  return Evaluate<rl::Discrete>(policy, config, cancel, on_step);
}
inline absl::StatusOr<EvalResult> Evaluate(const rl::ContinuousPolicy& policy,
                                           const EvalConfig& config,
                                           const util::CancelToken* cancel = nullptr,
                                           const ContinuousStepObserver& on_step = nullptr) {
  return Evaluate<rl::Box>(policy, config, cancel, on_step);
}

extern template absl::StatusOr<EvalResult> Evaluate<rl::Discrete>(const rl::Policy&,
                                                                  const EvalConfig&,
                                                                  const util::CancelToken*,
                                                                  const StepObserver&);
extern template absl::StatusOr<EvalResult> Evaluate<rl::Box>(const rl::ContinuousPolicy&,
                                                             const EvalConfig&,
                                                             const util::CancelToken*,
                                                             const ContinuousStepObserver&);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_EVALUATE_H_
