// Any saved policy of either action kind, ONNX teachers included: students::PolicyFromJson's
// formats plus "xrl.onnx_teacher" (OnnxPolicy for rl::Discrete, OnnxContinuousPolicy for rl::Box),
// which xrl_core cannot read because it links no ONNX.
#ifndef XRL_CORE_EXPORT_SAVED_POLICY_H_
#define XRL_CORE_EXPORT_SAVED_POLICY_H_

#include <memory>
#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "core/rl/action_space.h"

namespace xrl::exports {

// An ONNX teacher of the other action kind's environment is an InvalidArgumentError saying so.
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> SavedPolicyFromJson(
    const nlohmann::json& j);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_SAVED_POLICY_H_
