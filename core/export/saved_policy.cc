#include "core/export/saved_policy.h"

#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_policy.h"
#include "core/export/onnx_teacher_graph.h"
#include "core/students/policy_file.h"

namespace xrl::exports {

template <rl::ActionSpace Space>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> SavedPolicyFromJson(
    const nlohmann::json& j) {
  using Result = std::unique_ptr<typename Space::Policy>;
  if (IsSavedOnnxTeacher(j)) {
    using Onnx = std::conditional_t<Space::kContinuous, OnnxContinuousPolicy, OnnxPolicy>;
    absl::StatusOr<Onnx> p = Onnx::FromJson(j);
    if (!p.ok()) return p.status();
    return Result(std::make_unique<Onnx>(*std::move(p)));
  }
  return students::PolicyFromJson<Space>(j);
}

template absl::StatusOr<std::unique_ptr<rl::Policy>> SavedPolicyFromJson<rl::Discrete>(
    const nlohmann::json&);
template absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> SavedPolicyFromJson<rl::Box>(
    const nlohmann::json&);

}  // namespace xrl::exports
