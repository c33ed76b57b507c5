#include "core/data/collector.h"

#include <span>
#include <vector>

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

namespace {

int Outputs(const rl::Policy& policy) { return policy.num_actions(); }
int Outputs(const rl::ContinuousPolicy& policy) { return policy.action_dim(); }

// The action-kind part of one step: appends the policy's action at `obs` (discrete: with its
// probabilities) to `d` and steps `env` with it, overwriting `obs`.
absl::StatusOr<envs::StepResult> ActAndStep(const rl::Policy& policy, std::span<float> obs,
                                            envs::Env& env, Dataset& d) {
  const int action = policy.Act(obs);
  if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
  d.actions.push_back(action);
  const size_t at = d.probs.size();
  d.probs.resize(at + d.num_actions);
  policy.ActionProbabilities(obs, std::span<double>(d.probs).subspan(at));
  return env.Step(action, obs);
}

absl::StatusOr<envs::StepResult> ActAndStep(const rl::ContinuousPolicy& policy,
                                            std::span<float> obs, envs::Env& env,
                                            ContinuousDataset& d) {
  const size_t at = d.actions.size();
  d.actions.resize(at + d.action_dim);
  const std::span<float> action = std::span<float>(d.actions).subspan(at);
  policy.Act(obs, action);
  if (absl::Status s = env.ValidateAction(action); !s.ok()) return s;
  return env.Step(std::span<const float>(action), obs);
}

}  // namespace

template <rl::ActionSpace Space>
absl::StatusOr<DatasetOf<Space>> Collect(const typename Space::Policy& policy,
                                         const CollectConfig& config,
                                         const util::CancelToken* cancel) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(policy.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  const int env_outputs = Space::kContinuous ? env.action_dim() : env.num_actions();
  if (env.continuous_actions() != Space::kContinuous || policy.obs_dim() != env.obs_dim() ||
      Outputs(policy) != env_outputs) {
    return absl::InvalidArgumentError(absl::StrCat(
        "policy shapes do not fit ", env.spec().id,
        Space::kContinuous ? " (continuous actions needed)" : " (discrete actions needed)"));
  }
  DatasetOf<Space> d;
  d.env_id = policy.env_id();
  d.obs_dim = env.obs_dim();
  const size_t steps = static_cast<size_t>(config.steps);
  if constexpr (Space::kContinuous) {
    d.action_dim = env_outputs;
    d.actions.reserve(steps * d.action_dim);
  } else {
    d.num_actions = env_outputs;
    d.actions.reserve(steps);
    d.probs.reserve(steps * d.num_actions);
  }
  d.obs.reserve(steps * d.obs_dim);
  d.episode_ids.reserve(config.steps);
  std::vector<float> obs(d.obs_dim);
  int episode = 0;
  env.Reset(config.seed, obs);
  const bool has_value = policy.StateValue(obs).has_value();
  for (int t = 0; t < config.steps; ++t) {
    if (cancel != nullptr && t % 1000 == 0 && cancel->cancelled()) {
      return absl::CancelledError("collection cancelled");
    }
    d.obs.insert(d.obs.end(), obs.begin(), obs.end());
    d.episode_ids.push_back(episode);
    if (has_value) d.values.push_back(*policy.StateValue(obs));
    absl::StatusOr<envs::StepResult> r = ActAndStep(policy, obs, env, d);
    if (!r.ok()) return r.status();
    if (r->terminated || r->truncated) {
      // An environment served by another process reports its failure as terminated.
      if (absl::Status s = env.status(); !s.ok()) return s;
      ++episode;
      env.Reset(config.seed + static_cast<uint64_t>(episode), obs);
    }
  }
  if (absl::Status s = env.status(); !s.ok()) return s;
  return d;
}

template absl::StatusOr<Dataset> Collect<rl::Discrete>(const rl::Policy&, const CollectConfig&,
                                                       const util::CancelToken*);
template absl::StatusOr<ContinuousDataset> Collect<rl::Box>(const rl::ContinuousPolicy&,
                                                            const CollectConfig&,
                                                            const util::CancelToken*);

}  // namespace xrl::data
