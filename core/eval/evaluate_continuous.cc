#include "core/eval/evaluate_continuous.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/eval/eval_summary.h"

namespace xrl::eval {

absl::StatusOr<EvalResult> EvaluateContinuous(const rl::ContinuousPolicy& policy,
                                              const EvalConfig& config,
                                              const util::CancelToken* cancel,
                                              const ContinuousStepObserver& on_step) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(policy.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (!env.continuous_actions()) {
    return absl::InvalidArgumentError(absl::StrCat(env.spec().id, " has discrete actions"));
  }
  if (policy.obs_dim() != env.obs_dim() || policy.action_dim() != env.action_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("policy shapes (", policy.obs_dim(), " obs, ",
                                                   policy.action_dim(),
                                                   " action values) do not fit ", env.spec().id));
  }
  std::vector<float> obs(env.obs_dim());
  std::vector<float> action(env.action_dim());
  EvalResult result;
  for (int i = 0; i < config.episodes; ++i) {
    if (cancel != nullptr && cancel->cancelled()) {
      return absl::CancelledError("evaluation cancelled");
    }
    env.Reset(config.seed + static_cast<uint64_t>(i), obs);
    double total = 0.0;
    int length = 0;
    while (true) {
      policy.Act(obs, action);
      if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
      if (on_step) on_step(obs, action);
      const envs::StepResult r = env.Step(std::span<const float>(action), obs);
      total += r.reward;
      ++length;
      if (r.terminated || r.truncated) break;
    }
    result.returns.push_back(total);
    result.lengths.push_back(length);
  }
  Summarize(env.spec(), &result);
  return result;
}

}  // namespace xrl::eval
