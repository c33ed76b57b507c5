// Evaluation of any policy over full episodes with Gymnasium-compatible seeds.
#ifndef XRL_CORE_EVAL_EVALUATE_H_
#define XRL_CORE_EVAL_EVALUATE_H_

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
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
  double reward_threshold = 0.0;
  bool solved = false;  // mean >= the registry's reward threshold
};

// Called for every step with the observation the policy saw and the action it took.
using StepObserver = std::function<void(std::span<const float> obs, int action)>;

// Runs `policy` deterministically in its environment until each episode terminates or truncates.
// Checks `cancel` between episodes; `on_step` (may be null) sees every decision.
absl::StatusOr<EvalResult> Evaluate(const rl::Policy& policy, const EvalConfig& config,
                                    const util::CancelToken* cancel = nullptr,
                                    const StepObserver& on_step = nullptr);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_EVALUATE_H_
