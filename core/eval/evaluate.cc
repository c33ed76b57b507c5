#include "core/eval/evaluate.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/eval/eval_summary.h"

namespace xrl::eval {

absl::Status EvalConfig::Validate() const {
  if (episodes < 1 || episodes > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("episodes = ", episodes, " is out of range: allowed 1..100000"));
  }
  return absl::OkStatus();
}

absl::StatusOr<EvalResult> Evaluate(const rl::Policy& policy, const EvalConfig& config,
                                    const util::CancelToken* cancel, const StepObserver& on_step) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(policy.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (policy.obs_dim() != env.obs_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("policy expects ", policy.obs_dim(),
                                                   " observation values, ", env.spec().id,
                                                   " gives ", env.obs_dim()));
  }
  std::vector<float> obs(env.obs_dim());
  EvalResult result;
  for (int i = 0; i < config.episodes; ++i) {
    if (cancel != nullptr && cancel->cancelled())
      return absl::CancelledError("evaluation cancelled");
    env.Reset(config.seed + static_cast<uint64_t>(i), obs);
    double total = 0.0;
    int length = 0;
    while (true) {
      const int action = policy.Act(obs);
      if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
      if (on_step) on_step(obs, action);
      const envs::StepResult r = env.Step(action, obs);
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
