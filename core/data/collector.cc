#include "core/data/collector.h"

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::data {

absl::Status CollectConfig::Validate() const {
  if (steps < 1 || steps > 10000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("steps = ", steps, " is out of range: allowed 1..10000000"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Dataset> Collect(const rl::Policy& policy, const CollectConfig& config,
                                const util::CancelToken* cancel) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(policy.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (policy.obs_dim() != env.obs_dim() || policy.num_actions() != env.num_actions()) {
    return absl::InvalidArgumentError("policy dimensions do not match its environment");
  }
  Dataset d;
  d.env_id = policy.env_id();
  d.obs_dim = env.obs_dim();
  d.num_actions = env.num_actions();
  d.obs.reserve(static_cast<size_t>(config.steps) * d.obs_dim);
  d.actions.reserve(config.steps);
  d.episode_ids.reserve(config.steps);
  d.probs.reserve(static_cast<size_t>(config.steps) * d.num_actions);
  std::vector<float> obs(d.obs_dim);
  std::vector<double> probs(d.num_actions);
  int episode = 0;
  env.Reset(config.seed, obs);
  bool has_value = policy.StateValue(obs).has_value();
  for (int t = 0; t < config.steps; ++t) {
    if (cancel != nullptr && t % 1000 == 0 && cancel->cancelled()) {
      return absl::CancelledError("collection cancelled");
    }
    const int action = policy.Act(obs);
    if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
    policy.ActionProbabilities(obs, probs);
    d.obs.insert(d.obs.end(), obs.begin(), obs.end());
    d.actions.push_back(action);
    d.episode_ids.push_back(episode);
    d.probs.insert(d.probs.end(), probs.begin(), probs.end());
    if (has_value) d.values.push_back(*policy.StateValue(obs));
    const envs::StepResult r = env.Step(action, obs);
    if (r.terminated || r.truncated) {
      ++episode;
      env.Reset(config.seed + static_cast<uint64_t>(episode), obs);
    }
  }
  return d;
}

}  // namespace xrl::data
