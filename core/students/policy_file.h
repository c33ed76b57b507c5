// Loads any saved policy of either action kind from its JSON form, dispatching on the "format" key:
//   rl::Discrete: "xrl.ppo_teacher", "xrl.decision_tree", "xrl.logistic_regression";
//   rl::Box: "xrl.gaussian_ppo_teacher", "xrl.regression_tree", "xrl.linear_regression".
#ifndef XRL_CORE_STUDENTS_POLICY_FILE_H_
#define XRL_CORE_STUDENTS_POLICY_FILE_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "core/rl/action_space.h"

namespace xrl::students {

// Any other format (the other kind's included) is an InvalidArgumentError naming the allowed ones.
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> PolicyFromJson(const nlohmann::json& j);

// PolicyFromJson of a file's contents.
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> LoadPolicy(const std::string& path);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_POLICY_FILE_H_
