// Dataset files, one reader and writer for both action kinds: CSV with a header
// (obs_0..obs_{k-1},action[,episode][,value][,prob_0..]) like the reference datasets, and a
// versioned JSON form that keeps every extra.
#ifndef XRL_CORE_DATA_DATASET_IO_H_
#define XRL_CORE_DATA_DATASET_IO_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/action_space.h"

namespace xrl::data {

// Parses CSV text for environment `env_id`, which must have actions of kind Space (else an
// InvalidArgumentError naming the other kind). A UTF-8 byte order mark at the start is skipped.
// The header must start with obs_0..obs_{d-1},action (d = the environment's observation size);
// optional columns `episode`, `value` and, for discrete actions, prob_0..prob_{A-1} may follow.
// Rejected with the line and column named: wrong column count, non-numeric or non-finite cells,
// observations beyond float32, an episode outside 0..2147483647 or not whole, a probability
// outside [0, 1], zero rows; discrete: an action that is not one of 0..A-1; Box (one action value
// per row): an action whose float32 value lies outside the environment's action space (refused,
// not clipped).
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<DatasetOf<Space>> ParseCsv(const std::string& text, const std::string& env_id);
// ParseCsv of a file's contents; errors are prefixed with the path.
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<DatasetOf<Space>> ReadCsv(const std::string& path, const std::string& env_id);

// CSV with the header above; floats in shortest round-trip form, so ParseCsv gives back the same
// bits.
template <rl::ActionSpace Space>
std::string FormatCsv(const DatasetOf<Space>& d);
template <rl::ActionSpace Space>
absl::Status WriteCsv(const DatasetOf<Space>& d, const std::string& path);

inline constexpr int kDatasetFormatVersion = 1;

// Discrete: {"format": "xrl.dataset", "version": 1, "env_id", "obs_dim", "num_actions", "obs",
//  "actions", "episode_ids", "probs", "values"};
// Box: {"format": "xrl.continuous_dataset", "version": 1, "env_id", "obs_dim", "action_dim",
//  "obs", "actions", "episode_ids", "values"}.
// FromJson reads only its own kind's format and validates (DatasetOf::Validate, >= 1 row).
template <rl::ActionSpace Space>
nlohmann::json DatasetToJson(const DatasetOf<Space>& d);
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<DatasetOf<Space>> DatasetFromJson(const nlohmann::json& j);

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_DATASET_IO_H_
