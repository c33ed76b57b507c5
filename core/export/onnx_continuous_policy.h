// A continuous-action policy (Box action space) imported from an ONNX model: the graph's chosen
// output is the action, action_dim float values per observation (Stable-Baselines3's export:
// the Gaussian's mean, its first output; the graph may squash it with Tanh or clip it itself),
// clipped to the environment's action bounds as SB3's predict() does. The graph, op set and
// checks are OnnxPolicy's (onnx_policy.h); only the chosen output's subgraph is evaluated, so an
// SB3 export's value and log-probability heads never run.
#ifndef XRL_CORE_EXPORT_ONNX_CONTINUOUS_POLICY_H_
#define XRL_CORE_EXPORT_ONNX_CONTINUOUS_POLICY_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/env_spec.h"
#include "core/export/onnx_policy.h"
#include "core/export/vec_normalize.h"
#include "core/rl/continuous_policy.h"

namespace xrl::exports {

class OnnxContinuousPolicy final : public rl::ContinuousPolicy {
 public:
  // Parses and checks `bytes` for `env` (a continuous-action environment) as OnnxPolicy does;
  // options.output_kind must be kAuto or kAction and the output must hold env.action_dim()
  // FLOAT values per observation. With kAuto, an output computed through ReduceSum,
  // ReduceLogSumExp or GatherElements (a log-probability, SB3's third output) is refused, naming
  // the graph's outputs. (A value head of the same width cannot be told from an action: choose
  // the output by name.) InvalidArgumentError naming the field, node or output otherwise.
  static absl::StatusOr<OnnxContinuousPolicy> FromBytes(std::string_view bytes,
                                                        const envs::EnvSpec& env,
                                                        OnnxPolicyOptions options);

  OnnxContinuousPolicy(OnnxContinuousPolicy&&) noexcept;
  OnnxContinuousPolicy& operator=(OnnxContinuousPolicy&&) noexcept;
  ~OnnxContinuousPolicy() override;

  const std::string& env_id() const override;
  int obs_dim() const override;
  int action_dim() const override;
  // The output clipped to the action box per component; a NaN component becomes the
  // midpoint of its interval (the environment never sees a NaN).
  void Act(std::span<const float> obs, std::span<float> action) const override;
  // No value function: StateValue stays nullopt.

  // The output as the graph computes it (action_dim() values, before clipping).
  std::vector<float> Evaluate(std::span<const float> obs) const;

  const std::string& output() const;
  // Always kAction once loaded.
  OnnxOutputKind output_kind() const;
  const std::optional<VecNormalize>& obs_norm() const;
  const std::string& model_bytes() const;

  // OnnxPolicy's saved form ("xrl.onnx_teacher", output_kind "action"); FromJson re-imports the
  // model for the env_id's spec, which must have continuous actions.
  nlohmann::json ToJson() const;
  static absl::StatusOr<OnnxContinuousPolicy> FromJson(const nlohmann::json& j);

 private:
  struct Impl;
  explicit OnnxContinuousPolicy(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_CONTINUOUS_POLICY_H_
