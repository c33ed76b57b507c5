#include "core/data/continuous_collector.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::data {

absl::StatusOr<ContinuousDataset> CollectContinuous(const rl::ContinuousPolicy& policy,
                                                    const CollectConfig& config,
                                                    const util::CancelToken* cancel) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(policy.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (!env.continuous_actions() || policy.obs_dim() != env.obs_dim() ||
      policy.action_dim() != env.action_dim()) {
    return absl::InvalidArgumentError(
        absl::StrCat("policy shapes do not fit ", env.spec().id, " (continuous actions needed)"));
  }
  ContinuousDataset d;
  d.env_id = policy.env_id();
  d.obs_dim = env.obs_dim();
  d.action_dim = env.action_dim();
  const bool has_value = policy.StateValue(std::vector<float>(d.obs_dim, 0.f)).has_value();
  std::vector<float> obs(d.obs_dim), action(d.action_dim);
  int episode = 0;
  env.Reset(config.seed, obs);
  for (int t = 0; t < config.steps; ++t) {
    if (cancel != nullptr && t % 1000 == 0 && cancel->cancelled()) {
      return absl::CancelledError("collection cancelled");
    }
    policy.Act(obs, action);
    if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
    d.obs.insert(d.obs.end(), obs.begin(), obs.end());
    d.actions.insert(d.actions.end(), action.begin(), action.end());
    d.episode_ids.push_back(episode);
    if (has_value) d.values.push_back(*policy.StateValue(obs));
    const envs::StepResult r = env.Step(std::span<const float>(action), obs);
    if (r.terminated || r.truncated) {
      ++episode;
      env.Reset(config.seed + static_cast<uint64_t>(episode), obs);
    }
  }
  return d;
}

}  // namespace xrl::data
