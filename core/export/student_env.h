// The checks every exporter makes before it reads a student: the student's environment is
// registered and has discrete actions, and the student's shape matches it (an exporter indexes
// names, features and children by the student's fields).
#ifndef XRL_CORE_EXPORT_STUDENT_ENV_H_
#define XRL_CORE_EXPORT_STUDENT_ENV_H_

#include "absl/status/statusor.h"
#include "core/envs/env_spec.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"

namespace xrl::exports {

// Exported trees are at most this deep (exporters recurse, and a C function nests one block
// per level); CART's max_depth range ends at 32.
inline constexpr int kMaxExportDepth = 64;

// The registered spec of the tree's environment. InvalidArgumentError for an unknown or
// continuous-action environment, a dimension that differs from the spec's, a node whose feature,
// children, class counts or action are out of range, or a tree deeper than kMaxExportDepth.
absl::StatusOr<const envs::EnvSpec*> CheckTreeForExport(const students::DecisionTree& tree);

// The same for a logistic regression: its classes, weights and standardisation must fit the
// environment's dimensions, and every number must be finite.
absl::StatusOr<const envs::EnvSpec*> CheckLogRegForExport(
    const students::LogisticRegression& model);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_STUDENT_ENV_H_
