// The saved form of a network inside a teacher file: {"sizes", "activation", "params"}.
#ifndef XRL_CORE_RL_MLP_JSON_H_
#define XRL_CORE_RL_MLP_JSON_H_

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "core/nn/mlp.h"
#include "core/util/json_reader.h"

namespace xrl::rl {

nlohmann::json MlpToJson(const nn::Mlp& mlp);

// Reads MlpToJson's output with `r` (whose path names the network in errors): 2..16 layer sizes
// of 1..4096, "tanh" or "relu", exactly as many parameters as the sizes need.
absl::StatusOr<nn::Mlp> MlpFromJson(util::JsonReader r);

// Same architecture and identical parameter bits.
bool SameMlp(const nn::Mlp& a, const nn::Mlp& b);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_MLP_JSON_H_
