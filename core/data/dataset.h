// A behaviour-cloning dataset: observations and the teacher's actions, with optional per-step
// extras (episode ids, the teacher's action probabilities and value estimates).
#ifndef XRL_CORE_DATA_DATASET_H_
#define XRL_CORE_DATA_DATASET_H_

#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace xrl::data {

// Invariants (checked by Validate): obs.size() == size() * obs_dim; every action in
// [0, num_actions); the optional vectors are empty or have one entry per row (probs: num_actions
// per row, row-major).
struct Dataset {
  std::string env_id;
  int obs_dim = 0;
  int num_actions = 0;
  std::vector<float> obs;        // row-major size() x obs_dim, float32 as the env returned
  std::vector<int> actions;      // the teacher's action per row
  std::vector<int> episode_ids;  // optional: episode index per row
  std::vector<double> probs;     // optional: teacher's action probabilities per row
  std::vector<double> values;    // optional: teacher's value estimate per row

  int size() const { return static_cast<int>(actions.size()); }
  std::span<const float> row(int i) const {
    return {obs.data() + static_cast<size_t>(i) * obs_dim, static_cast<size_t>(obs_dim)};
  }
  // Per-class row counts (num_actions entries).
  std::vector<int> ClassCounts() const;

  // Checks the invariants above, that the env id is registered with matching dimensions and that
  // every observation is finite.
  absl::Status Validate() const;
};

// Sample weights for fitting to `d`: empty (every row weighs 1) or one finite, non-negative weight
// per row. InvalidArgumentError naming the count or the first bad row otherwise.
absl::Status ValidateWeights(const Dataset& d, std::span<const double> weights);

// Rows [begin, end) of `d`, extras included. Precondition: 0 <= begin <= end <= d.size().
Dataset Slice(const Dataset& d, int begin, int end);

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_DATASET_H_
