// Students as one self-contained C99 function, for microcontrollers and other programs:
//   int xrl_policy_<name>(const float obs[F])
// returns the action for a raw float32 observation (as the environment returns it). A tree is
// nested if/else on the float32 thresholds TreeToOnnx uses (Float32AtMost, so it decides exactly
// as xrl for every float32 observation, NaN to the else branch); a logistic regression computes
// xrl's logits in double and returns the first largest. Feature and action names are in
// comments; no allocation, no libm, no headers. The same model and name give the same bytes.
// Thread-safe.
#ifndef XRL_CORE_EXPORT_C_EXPORT_H_
#define XRL_CORE_EXPORT_C_EXPORT_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"

namespace xrl::exports {

// `name` must be a C identifier suffix: 1..64 characters of [A-Za-z0-9_]
// (InvalidArgumentError naming it otherwise). InvalidArgumentError as TreeToOnnx for a tree that
// does not fit its environment.
absl::StatusOr<std::string> TreeToC(const students::DecisionTree& tree, absl::string_view name);
absl::StatusOr<std::string> LogRegToC(const students::LogisticRegression& model,
                                      absl::string_view name);

// OkStatus for a valid `name`; otherwise InvalidArgumentError "'<name>' is not a C identifier
// suffix: 1..64 characters of [A-Za-z0-9_]" (callers prefix the field that held it).
absl::Status ValidateCName(absl::string_view name);

// A valid `name` from free text: lower case, every other character than [a-z0-9_] an '_', cut
// to 64 characters; "policy" for empty text. ("CartPole-v1 tree-d3" -> "cartpole_v1_tree_d3")
std::string CName(absl::string_view text);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_C_EXPORT_H_
