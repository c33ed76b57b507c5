#include "core/export/saved_policy.h"

#include "core/export/onnx_policy.h"
#include "core/students/policy_file.h"

namespace xrl::exports {

absl::StatusOr<std::unique_ptr<rl::Policy>> SavedPolicyFromJson(const nlohmann::json& j) {
  if (j.is_object() && j.contains("format") && j["format"] == "xrl.onnx_teacher") {
    absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromJson(j);
    if (!p.ok()) return p.status();
    return std::unique_ptr<rl::Policy>(std::make_unique<OnnxPolicy>(*std::move(p)));
  }
  return students::PolicyFromJson(j);
}

}  // namespace xrl::exports
