#include "core/data/dataset.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::data {

std::vector<int> Dataset::ClassCounts() const {
  std::vector<int> counts(num_actions, 0);
  for (int a : actions) ++counts[a];
  return counts;
}

absl::Status Dataset::Validate() const {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  if ((*spec)->continuous_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat(env_id, " has continuous actions: its datasets are ContinuousDatasets"));
  }
  if (obs_dim != (*spec)->obs_dim() || num_actions != (*spec)->num_actions()) {
    return absl::InvalidArgumentError(absl::StrCat("dataset dimensions (", obs_dim, " obs, ",
                                                   num_actions, " actions) do not match ", env_id));
  }
  const size_t n = actions.size();
  if (obs.size() != n * obs_dim) {
    return absl::InvalidArgumentError("dataset: observation count does not match action count");
  }
  for (size_t i = 0; i < n; ++i) {
    if (actions[i] < 0 || actions[i] >= num_actions) {
      return absl::InvalidArgumentError(absl::StrCat("dataset row ", i, ": action ", actions[i],
                                                     " out of range 0..", num_actions - 1));
    }
  }
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!std::isfinite(obs[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("dataset row ", i / obs_dim, ": obs_", i % obs_dim, " is not finite"));
    }
  }
  if (!episode_ids.empty() && episode_ids.size() != n) {
    return absl::InvalidArgumentError("dataset: episode_ids length differs from rows");
  }
  if (!probs.empty() && probs.size() != n * num_actions) {
    return absl::InvalidArgumentError("dataset: probs length differs from rows x actions");
  }
  if (!values.empty() && values.size() != n) {
    return absl::InvalidArgumentError("dataset: values length differs from rows");
  }
  return absl::OkStatus();
}

absl::Status ValidateWeights(const Dataset& d, std::span<const double> weights) {
  if (weights.empty()) return absl::OkStatus();
  if (weights.size() != d.actions.size()) {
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

Dataset Slice(const Dataset& d, int begin, int end) {
  Dataset out;
  out.env_id = d.env_id;
  out.obs_dim = d.obs_dim;
  out.num_actions = d.num_actions;
  out.obs.assign(d.obs.begin() + static_cast<size_t>(begin) * d.obs_dim,
                 d.obs.begin() + static_cast<size_t>(end) * d.obs_dim);
  out.actions.assign(d.actions.begin() + begin, d.actions.begin() + end);
  if (!d.episode_ids.empty()) {
    out.episode_ids.assign(d.episode_ids.begin() + begin, d.episode_ids.begin() + end);
  }
  if (!d.probs.empty()) {
    out.probs.assign(d.probs.begin() + static_cast<size_t>(begin) * d.num_actions,
                     d.probs.begin() + static_cast<size_t>(end) * d.num_actions);
  }
  if (!d.values.empty()) out.values.assign(d.values.begin() + begin, d.values.begin() + end);
  return out;
}

}  // namespace xrl::data
