// A discrete-action policy imported from an ONNX model (an MLP as Stable-Baselines3's or
// torch.onnx.export's writer produces it), evaluated with Eigen: xrl has no ONNX runtime.
//
// Supported: one float32 graph input (the observation, [N, F] or [F], N symbolic or 1), float32,
// int64 and int32 initializers and Constant nodes, and the ai.onnx ops onnx_ops.h lists (what
// torch.onnx.export writes for MLP policies and Stable-Baselines3's policies, opsets 7..21).
// Everything else is refused with an error naming the node and its op and listing the supported
// ops. Only the nodes the chosen output needs are evaluated (an SB3 export's value and
// log-probability heads never run), and an ArgMax output (possibly behind Cast/Reshape) is read
// through the scores it is the argmax of.
#ifndef XRL_CORE_EXPORT_ONNX_POLICY_H_
#define XRL_CORE_EXPORT_ONNX_POLICY_H_

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/envs/env_spec.h"
#include "core/export/vec_normalize.h"
#include "core/rl/policy.h"

namespace xrl::exports {

// Models larger than this are refused before parsing.
inline constexpr int64_t kMaxOnnxPolicyBytes = int64_t{64} << 20;

// What the chosen graph output holds (per observation).
enum class OnnxOutputKind {
  kAuto,           // int64: action; from Softmax: probabilities; from LogSoftmax: logits; else
                   // by name ("action", "log"/"logit", "prob"); else one value: action, more:
                   // logits
  kLogits,         // num_actions scores; the action is their argmax, probabilities their softmax
  kProbabilities,  // num_actions probabilities; the action is their argmax
  kAction,         // one action index (int64, or float holding an integer); for a
                   // continuous-action teacher (OnnxContinuousPolicy, whose only kind this is)
                   // the action's action_dim float values
};
// "auto", "logits", "probabilities", "action".
const char* OnnxOutputKindName(OnnxOutputKind kind);
absl::StatusOr<OnnxOutputKind> ParseOnnxOutputKind(absl::string_view name);

struct OnnxPolicyOptions {
  // The graph output that decides the action; empty: the graph's first output. With output_kind
  // kAuto or kLogits, an output that is an ArgMax's result is read through the ArgMax's input
  // (behind a Softmax, the Softmax's input) as the teacher's logits.
  std::string output = "";
  OnnxOutputKind output_kind = OnnxOutputKind::kAuto;
  // Applied to raw observations before the graph (a teacher trained behind VecNormalize).
  std::optional<VecNormalize> obs_norm = std::nullopt;
};

// A teacher (OnnxPolicy, or OnnxContinuousPolicy for a Box action space) from its ToJson form:
// the saved bytes, environment, output and normaliser through Policy::FromBytes. Instantiated for
// both in onnx_policy.cc.
template <typename Policy>
absl::StatusOr<Policy> OnnxTeacherFromJson(const nlohmann::json& j);

class OnnxPolicy final : public rl::Policy {
 public:
  // Version of the saved form written by ToJson.
  static constexpr int kFormatVersion = 1;

  // Parses and checks `bytes` (a serialised ModelProto) for `env` (a discrete-action
  // environment; continuous ones have OnnxContinuousPolicy): the graph is sorted, every node's
  // shapes are checked by one evaluation of a zero observation, and the output must hold
  // env.num_actions() scores or one action. With output_kind kAuto, a one-value float output
  // that looks like a value head (a Gemm/MatMul's result) or a log-probability (computed through
  // ReduceSum, ReduceLogSumExp or GatherElements) is refused, naming the graph's outputs.
  // InvalidArgumentError naming the node and op (or the input, output or initializer) otherwise.
  static absl::StatusOr<OnnxPolicy> FromBytes(std::string_view bytes, const envs::EnvSpec& env,
                                              OnnxPolicyOptions options);

  OnnxPolicy(OnnxPolicy&&) noexcept;
  OnnxPolicy& operator=(OnnxPolicy&&) noexcept;
  ~OnnxPolicy() override;

  const std::string& env_id() const override;
  int obs_dim() const override;
  int num_actions() const override;
  // The argmax of the scores (ties to the lowest action), or the action output (values outside
  // 0..num_actions()-1 are clamped into it).
  int Act(std::span<const float> obs) const override;
  // The probabilities output, the softmax of logits, or a one-hot of the action output.
  void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const override;
  // The logits output as read; for a probabilities output their logarithm (floored at 1e-300);
  // false for an action output.
  bool ActionLogits(std::span<const float> obs, std::span<double> logits) const override;
  // No value function: StateValue stays nullopt (VIPER's "critic" Q estimator refuses such a
  // teacher; "rollout" works).

  // The graph output the policy reads and its kind (never kAuto once loaded).
  const std::string& output() const;
  OnnxOutputKind output_kind() const;
  const std::optional<VecNormalize>& obs_norm() const;
  // The model's bytes as imported.
  const std::string& model_bytes() const;

  // The raw values of the chosen output for one observation (scores or one action index).
  std::vector<float> Evaluate(std::span<const float> obs) const;

  // {"format": "xrl.onnx_teacher", "version", "env_id", "output", "output_kind", "obs_norm"
  // (VecNormalize's form or null), "onnx_base64" (the model bytes)}.
  nlohmann::json ToJson() const;
  // Reads ToJson's output (every key required) and re-imports the model for the env_id's spec.
  static absl::StatusOr<OnnxPolicy> FromJson(const nlohmann::json& j);

 private:
  struct Impl;
  explicit OnnxPolicy(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_POLICY_H_
