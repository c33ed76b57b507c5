// A behaviour-cloning dataset, one type for both action kinds: observations and the teacher's
// actions, with optional per-step extras (episode ids, value estimates). What differs between
// the kinds is how an action is stored, named by the action-space parameter:
//   DatasetOf<rl::Discrete> (Dataset): one action id per row, in [0, num_actions), and optionally
//     the teacher's action probabilities;
//   DatasetOf<rl::Box> (ContinuousDataset): action_dim float32 values per row (the teacher's
//     deterministic, clipped action).
#ifndef XRL_CORE_DATA_DATASET_H_
#define XRL_CORE_DATA_DATASET_H_

#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/rl/action_space.h"

namespace xrl::data {

namespace internal {

// The action columns of DatasetOf<Space>. num_outputs(): the teacher's outputs per row (classes,
// or action components), as Tree::num_outputs.
template <typename Space>
struct ActionColumns;

template <>
struct ActionColumns<rl::Discrete> {
  int num_actions = 0;
  std::vector<int> actions;   // the teacher's action per row
  std::vector<double> probs;  // optional: teacher's action probabilities, num_actions per row

  int size() const { return static_cast<int>(actions.size()); }
  int num_outputs() const { return num_actions; }
  // Per-class row counts (num_actions entries).
  std::vector<int> ClassCounts() const;
};

template <>
struct ActionColumns<rl::Box> {
  int action_dim = 0;
  std::vector<float> actions;  // row-major size() x action_dim, the float32 actions

  int size() const { return action_dim > 0 ? static_cast<int>(actions.size()) / action_dim : 0; }
  int num_outputs() const { return action_dim; }
  std::span<const float> action(int i) const {
    return {actions.data() + static_cast<size_t>(i) * action_dim, static_cast<size_t>(action_dim)};
  }
};

}  // namespace internal

// Invariants (checked by Validate): obs.size() == size() * obs_dim; discrete: every action in
// [0, num_actions), probs empty or num_actions per row; Box: actions.size() == size() *
// action_dim, every action finite; episode_ids and values empty or one entry per row.
template <rl::ActionSpace Space>
struct DatasetOf : internal::ActionColumns<Space> {
  std::string env_id;
  int obs_dim = 0;
  std::vector<float> obs;        // row-major size() x obs_dim, float32 as the env returned
  std::vector<int> episode_ids;  // optional: episode index per row
  std::vector<double> values;    // optional: teacher's value estimate per row

  std::span<const float> row(int i) const {
    return {obs.data() + static_cast<size_t>(i) * obs_dim, static_cast<size_t>(obs_dim)};
  }

  // Population standard deviation of each feature over the rows (zeros for an empty dataset): the
  // scale counterfactuals and policy maps measure changes in.
  std::vector<double> FeatureStd() const;

  // Checks the invariants above, that the env id is a registered environment of this action kind
  // with matching dimensions, and that every observation is finite.
  absl::Status Validate() const;
};

using Dataset = DatasetOf<rl::Discrete>;
using ContinuousDataset = DatasetOf<rl::Box>;

// Sample weights for fitting to `d`: empty (every row weighs 1) or one finite, non-negative weight
// per row. InvalidArgumentError naming the count or the first bad row otherwise.
template <rl::ActionSpace Space>
absl::Status ValidateWeights(const DatasetOf<Space>& d, std::span<const double> weights);

// Rows [begin, end) of `d`, extras included. Precondition: 0 <= begin <= end <= d.size().
template <rl::ActionSpace Space>
DatasetOf<Space> Slice(const DatasetOf<Space>& d, int begin, int end);

extern template struct DatasetOf<rl::Discrete>;
extern template struct DatasetOf<rl::Box>;

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_DATASET_H_
