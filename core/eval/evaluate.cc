#include "core/eval/evaluate.h"

#include <memory>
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

template <rl::ActionSpace Space>
absl::StatusOr<EvalResult> Evaluate(const typename Space::Policy& policy, const EvalConfig& config,
                                    const util::CancelToken* cancel,
                                    const StepObserverOf<Space>& on_step) {
  using Kind = ActionKind<Space>;
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(policy.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (env.continuous_actions() != Space::kContinuous) {
    return absl::InvalidArgumentError(
        absl::StrCat(env.spec().id, " has ", env.continuous_actions() ? "continuous" : "discrete",
                     " actions; the policy acts in the other kind"));
  }
  if (policy.obs_dim() != env.obs_dim() || Kind::Outputs(policy) != Kind::Outputs(env)) {
    return absl::InvalidArgumentError(
        absl::StrCat("policy shapes (", policy.obs_dim(), " observation values, ",
                     Kind::Outputs(policy), " action outputs) do not fit ", env.spec().id, " (",
                     env.obs_dim(), ", ", Kind::Outputs(env), ")"));
  }
  std::vector<float> obs(env.obs_dim());
  Actor<Space> actor(Kind::Outputs(env));
  EvalResult result;
  for (int i = 0; i < config.episodes; ++i) {
    if (cancel != nullptr && cancel->cancelled()) {
      return absl::CancelledError("evaluation cancelled");
    }
    env.Reset(config.seed + static_cast<uint64_t>(i), obs);
    double total = 0.0;
    int length = 0;
    while (true) {
      const ActionOf<Space> action = actor.Act(policy, obs);
      if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
      if (on_step) on_step(obs, action);
      const envs::StepResult r = env.Step(action, obs);
      total += r.reward;
      ++length;
      if (r.terminated || r.truncated) break;
    }
    // An environment served by another process reports its failure as terminated.
    if (absl::Status s = env.status(); !s.ok()) return s;
    result.returns.push_back(total);
    result.lengths.push_back(length);
  }
  Summarize(env.spec(), &result);
  return result;
}

template absl::StatusOr<EvalResult> Evaluate<rl::Discrete>(const rl::Policy&, const EvalConfig&,
                                                           const util::CancelToken*,
                                                           const StepObserver&);
template absl::StatusOr<EvalResult> Evaluate<rl::Box>(const rl::ContinuousPolicy&,
                                                      const EvalConfig&, const util::CancelToken*,
                                                      const ContinuousStepObserver&);

}  // namespace xrl::eval
