// Evaluation of a continuous-action policy over full episodes with Gymnasium-compatible seeds
// (the counterpart of Evaluate for rl::ContinuousPolicy).
#ifndef XRL_CORE_EVAL_EVALUATE_CONTINUOUS_H_
#define XRL_CORE_EVAL_EVALUATE_CONTINUOUS_H_

#include <functional>
#include <span>

#include "absl/status/statusor.h"
#include "core/eval/evaluate.h"
#include "core/rl/continuous_policy.h"
#include "core/util/cancel_token.h"

namespace xrl::eval {

// Called for every step with the observation the policy saw and the action it took.
using ContinuousStepObserver =
    std::function<void(std::span<const float> obs, std::span<const float> action)>;

// Runs `policy` deterministically (its Act) until each episode terminates or truncates; episode i
// is reset with config.seed + i. `solved` is false, and reward_threshold 0, for an environment
// registered without a threshold (Pendulum-v1). A policy action that the environment refuses
// (NaN, wrong size) is an InvalidArgumentError. Checks `cancel` between episodes.
absl::StatusOr<EvalResult> EvaluateContinuous(const rl::ContinuousPolicy& policy,
                                              const EvalConfig& config,
                                              const util::CancelToken* cancel = nullptr,
                                              const ContinuousStepObserver& on_step = nullptr);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_EVALUATE_CONTINUOUS_H_
