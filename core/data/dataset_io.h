// Dataset files: CSV with a header (obs_0..obs_{k-1},action[,episode][,value][,prob_0..]) like
// the reference datasets, and a versioned JSON form that keeps every extra.
#ifndef XRL_CORE_DATA_DATASET_IO_H_
#define XRL_CORE_DATA_DATASET_IO_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "core/data/continuous_dataset.h"
#include "core/data/dataset.h"

namespace xrl::data {

// Parses CSV text for environment `env_id`. The header must start with obs_0..obs_{d-1},action
// (d = the environment's observation size); optional columns `episode`, `value` and
// prob_0..prob_{A-1} may follow. Rejected with the line and column named: wrong column count,
// non-numeric or non-finite cells, an action outside 0..A-1, a non-integer action, zero rows.
absl::StatusOr<Dataset> ParseCsv(const std::string& text, const std::string& env_id);
absl::StatusOr<Dataset> ReadCsv(const std::string& path, const std::string& env_id);

// Continuous-action environments (one action value): the header obs_0..obs_{d-1},action
// [,episode][,value], as the regression reference datasets; the action is a float (read as
// float32), otherwise rejected as ParseCsv rejects. A discrete environment's id is an
// InvalidArgumentError pointing to ParseCsv (and the other way round).
absl::StatusOr<ContinuousDataset> ParseContinuousCsv(const std::string& text,
                                                     const std::string& env_id);
absl::StatusOr<ContinuousDataset> ReadContinuousCsv(const std::string& path,
                                                    const std::string& env_id);
// The same header; values in shortest round-trip form (ParseContinuousCsv gives the same bits).
std::string FormatContinuousCsv(const ContinuousDataset& d);

// CSV with the header above; floats in shortest round-trip form, so ParseCsv gives back the same
// bits.
std::string FormatCsv(const Dataset& d);
absl::Status WriteCsv(const Dataset& d, const std::string& path);

inline constexpr int kDatasetFormatVersion = 1;

// {"format": "xrl.dataset", "version": 1, "env_id", "obs_dim", "num_actions", "obs", "actions",
//  "episode_ids", "probs", "values"}.
nlohmann::json DatasetToJson(const Dataset& d);
absl::StatusOr<Dataset> DatasetFromJson(const nlohmann::json& j);

// {"format": "xrl.continuous_dataset", "version": 1, "env_id", "obs_dim", "action_dim", "obs",
//  "actions", "episode_ids", "values"}; FromJson validates (ContinuousDataset::Validate, >= 1 row).
nlohmann::json ContinuousDatasetToJson(const ContinuousDataset& d);
absl::StatusOr<ContinuousDataset> ContinuousDatasetFromJson(const nlohmann::json& j);

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_DATASET_IO_H_
