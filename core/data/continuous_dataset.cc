#include "core/data/continuous_dataset.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::data {

absl::Status ContinuousDataset::Validate() const {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  if (!(*spec)->continuous_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat(env_id, " has discrete actions: its datasets hold action ids"));
  }
  if (obs_dim != (*spec)->obs_dim() || action_dim != (*spec)->action_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("dataset dimensions (", obs_dim, " obs, ",
                                                   action_dim, " action values) do not match ",
                                                   env_id));
  }
  if (actions.size() % action_dim != 0) {
    return absl::InvalidArgumentError("dataset: action values are not a whole number of rows");
  }
  const size_t n = static_cast<size_t>(size());
  if (obs.size() != n * obs_dim) {
    return absl::InvalidArgumentError("dataset: observation count does not match action count");
  }
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!std::isfinite(obs[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("dataset row ", i / obs_dim, ": obs_", i % obs_dim, " is not finite"));
    }
  }
  for (size_t i = 0; i < actions.size(); ++i) {
    if (!std::isfinite(actions[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("dataset row ", i / action_dim, ": the action is not finite"));
    }
  }
  if (!episode_ids.empty() && episode_ids.size() != n) {
    return absl::InvalidArgumentError("dataset: episode_ids length differs from rows");
  }
  if (!values.empty() && values.size() != n) {
    return absl::InvalidArgumentError("dataset: values length differs from rows");
  }
  return absl::OkStatus();
}

absl::Status ValidateWeights(const ContinuousDataset& d, std::span<const double> weights) {
  if (weights.empty()) return absl::OkStatus();
  if (static_cast<int>(weights.size()) != d.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "weights has ", weights.size(), " entries; the dataset has ", d.size(), " rows"));
  }
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!(std::isfinite(weights[i]) && weights[i] >= 0.0)) {
      return absl::InvalidArgumentError(absl::StrCat("the weight of row ", i, " is ", weights[i],
                                                     ": weights must be finite and >= 0"));
    }
  }
  return absl::OkStatus();
}

}  // namespace xrl::data
