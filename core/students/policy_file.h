// Loads any saved policy (PPO teacher, decision tree, logistic regression) from its JSON form,
// dispatching on the "format" key.
#ifndef XRL_CORE_STUDENTS_POLICY_FILE_H_
#define XRL_CORE_STUDENTS_POLICY_FILE_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "core/rl/policy.h"

namespace xrl::students {

absl::StatusOr<std::unique_ptr<rl::Policy>> PolicyFromJson(const nlohmann::json& j);
absl::StatusOr<std::unique_ptr<rl::Policy>> LoadPolicy(const std::string& path);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_POLICY_FILE_H_
