// Loads any saved continuous-action policy (Gaussian PPO teacher, regression tree, linear
// student) from its JSON form, dispatching on the "format" key (PolicyFromJson's counterpart).
#ifndef XRL_CORE_STUDENTS_CONTINUOUS_POLICY_FILE_H_
#define XRL_CORE_STUDENTS_CONTINUOUS_POLICY_FILE_H_

#include <memory>
#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "core/rl/continuous_policy.h"

namespace xrl::students {

// "xrl.gaussian_ppo_teacher", "xrl.regression_tree" or "xrl.linear_regression"; anything else is
// an InvalidArgumentError naming the allowed formats.
absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> ContinuousPolicyFromJson(
    const nlohmann::json& j);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_CONTINUOUS_POLICY_FILE_H_
