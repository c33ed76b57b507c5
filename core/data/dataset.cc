#include "core/data/dataset.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::data {
namespace internal {

std::vector<int> ActionColumns<rl::Discrete>::ClassCounts() const {
  std::vector<int> counts(num_actions, 0);
  for (int a : actions) ++counts[a];
  return counts;
}

}  // namespace internal

namespace {

// The action-kind part of Validate, after the dimensions: every action's value.
absl::Status ValidateActions(const Dataset& d) {
  for (int i = 0; i < d.size(); ++i) {
    if (d.actions[i] < 0 || d.actions[i] >= d.num_actions) {
      return absl::InvalidArgumentError(absl::StrCat("dataset row ", i, ": action ", d.actions[i],
                                                     " out of range 0..", d.num_actions - 1));
    }
  }
  if (!d.probs.empty() && d.probs.size() != d.actions.size() * d.num_actions) {
    return absl::InvalidArgumentError("dataset: probs length differs from rows x actions");
  }
  return absl::OkStatus();
}

absl::Status ValidateActions(const ContinuousDataset& d) {
  if (d.actions.size() % d.action_dim != 0) {
    return absl::InvalidArgumentError("dataset: action values are not a whole number of rows");
  }
  for (size_t i = 0; i < d.actions.size(); ++i) {
    if (!std::isfinite(d.actions[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("dataset row ", i / d.action_dim, ": the action is not finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

template <rl::ActionSpace Space>
absl::Status DatasetOf<Space>::Validate() const {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  const bool continuous = (*spec)->continuous_actions();
  if (continuous != Space::kContinuous) {
    return absl::InvalidArgumentError(absl::StrCat(
        env_id, continuous ? " has continuous actions: its datasets are ContinuousDatasets"
                           : " has discrete actions: its datasets hold action ids"));
  }
  const int outputs = continuous ? (*spec)->action_dim() : (*spec)->num_actions();
  if (obs_dim != (*spec)->obs_dim() || this->num_outputs() != outputs) {
    return absl::InvalidArgumentError(
        absl::StrCat("dataset dimensions (", obs_dim, " obs, ", this->num_outputs(),
                     continuous ? " action values" : " actions", ") do not match ", env_id));
  }
  if (absl::Status s = ValidateActions(*this); !s.ok()) return s;
  const size_t n = static_cast<size_t>(this->size());
  if (obs.size() != n * obs_dim) {
    return absl::InvalidArgumentError("dataset: observation count does not match action count");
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
  if (!values.empty() && values.size() != n) {
    return absl::InvalidArgumentError("dataset: values length differs from rows");
  }
  return absl::OkStatus();
}

template <rl::ActionSpace Space>
absl::Status ValidateWeights(const DatasetOf<Space>& d, std::span<const double> weights) {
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

template <rl::ActionSpace Space>
std::vector<double> DatasetOf<Space>::FeatureStd() const {
  std::vector<double> mean(obs_dim, 0.0);
  std::vector<double> var(obs_dim, 0.0);
  const int n = this->size();
  if (n == 0) return var;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < obs_dim; ++j) mean[j] += row(i)[j];
  }
  for (double& m : mean) m /= n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < obs_dim; ++j) {
      const double e = row(i)[j] - mean[j];
      var[j] += e * e;
    }
  }
  for (double& v : var) v = std::sqrt(v / n);
  return var;
}

namespace {

// Entries [begin * width, end * width) of `v`, or an empty vector when `v` is empty.
template <typename T>
std::vector<T> Rows(const std::vector<T>& v, int begin, int end, size_t width) {
  if (v.empty()) return {};
  return std::vector<T>(v.begin() + static_cast<size_t>(begin) * width,
                        v.begin() + static_cast<size_t>(end) * width);
}

}  // namespace

template <rl::ActionSpace Space>
DatasetOf<Space> Slice(const DatasetOf<Space>& d, int begin, int end) {
  DatasetOf<Space> out;
  out.env_id = d.env_id;
  out.obs_dim = d.obs_dim;
  out.obs = Rows(d.obs, begin, end, d.obs_dim);
  if constexpr (Space::kContinuous) {
    out.action_dim = d.action_dim;
    out.actions = Rows(d.actions, begin, end, d.action_dim);
  } else {
    out.num_actions = d.num_actions;
    out.actions = Rows(d.actions, begin, end, 1);
    out.probs = Rows(d.probs, begin, end, d.num_actions);
  }
  out.episode_ids = Rows(d.episode_ids, begin, end, 1);
  out.values = Rows(d.values, begin, end, 1);
  return out;
}

template struct DatasetOf<rl::Discrete>;
template struct DatasetOf<rl::Box>;
template absl::Status ValidateWeights(const Dataset&, std::span<const double>);
template absl::Status ValidateWeights(const ContinuousDataset&, std::span<const double>);
template Dataset Slice(const Dataset&, int, int);
template ContinuousDataset Slice(const ContinuousDataset&, int, int);

}  // namespace xrl::data
