// Any saved discrete-action policy, ONNX teachers included: students::PolicyFromJson's formats
// plus "xrl.onnx_teacher" (OnnxPolicy), which xrl_core cannot read because it links no ONNX.
#ifndef XRL_CORE_EXPORT_SAVED_POLICY_H_
#define XRL_CORE_EXPORT_SAVED_POLICY_H_

#include <memory>
#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "core/rl/policy.h"

namespace xrl::exports {

absl::StatusOr<std::unique_ptr<rl::Policy>> SavedPolicyFromJson(const nlohmann::json& j);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_SAVED_POLICY_H_
