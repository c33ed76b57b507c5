// A behaviour-cloning dataset for a continuous-action environment: observations and the teacher's
// float actions (its deterministic, clipped action), with optional episode ids and values.
#ifndef XRL_CORE_DATA_CONTINUOUS_DATASET_H_
#define XRL_CORE_DATA_CONTINUOUS_DATASET_H_

#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace xrl::data {

// Invariants (checked by Validate): obs.size() == size() * obs_dim, actions.size() == size() *
// action_dim; the optional vectors are empty or have one entry per row.
struct ContinuousDataset {
  std::string env_id;
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<float> obs;        // row-major size() x obs_dim, float32 as the env returned
  std::vector<float> actions;    // row-major size() x action_dim, the float32 actions
  std::vector<int> episode_ids;  // optional: episode index per row
  std::vector<double> values;    // optional: teacher's value estimate per row

  int size() const { return action_dim > 0 ? static_cast<int>(actions.size()) / action_dim : 0; }
  std::span<const float> row(int i) const {
    return {obs.data() + static_cast<size_t>(i) * obs_dim, static_cast<size_t>(obs_dim)};
  }
  std::span<const float> action(int i) const {
    return {actions.data() + static_cast<size_t>(i) * action_dim, static_cast<size_t>(action_dim)};
  }

  // Checks the invariants above, that the env id is a registered continuous-action environment
  // with matching dimensions, and that every observation and action is finite.
  absl::Status Validate() const;
};

// Sample weights for fitting to `d`: empty (every row weighs 1) or one finite, non-negative weight
// per row. InvalidArgumentError naming the count or the first bad row otherwise.
absl::Status ValidateWeights(const ContinuousDataset& d, std::span<const double> weights);

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_CONTINUOUS_DATASET_H_
