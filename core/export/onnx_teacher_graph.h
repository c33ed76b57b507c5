// What the two kinds of imported ONNX teacher share (OnnxPolicy for discrete actions,
// OnnxContinuousPolicy for Box actions): the model's size limit and parse, the observation
// normaliser, the compiled graph of the chosen output, one evaluation per decision into stack
// buffers, and the saved form "xrl.onnx_teacher".
#ifndef XRL_CORE_EXPORT_ONNX_TEACHER_GRAPH_H_
#define XRL_CORE_EXPORT_ONNX_TEACHER_GRAPH_H_

#include <algorithm>
#include <array>
#include <cassert>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/env_spec.h"
#include "core/export/onnx_graph.h"
#include "core/export/vec_normalize.h"

namespace xrl::exports {

// Immutable after Load; WithOutput is thread-safe (OnnxGraph::Run is).
class OnnxTeacherGraph {
 public:
  // Version of the saved form ToJson writes.
  static constexpr int kFormatVersion = 1;

  // Checks the size (at most kMaxOnnxPolicyBytes, before parsing), `obs_norm` (for env's
  // obs_dim; errors name "obs_norm.<field>"), parses `bytes` as a ModelProto and compiles the
  // graph for env.obs_dim() (OnnxGraph::Compile). InvalidArgumentError otherwise.
  static absl::StatusOr<OnnxTeacherGraph> Load(std::string_view bytes, const envs::EnvSpec& env,
                                               std::optional<VecNormalize> obs_norm,
                                               const OnnxGraphOptions& options);

  const std::string& env_id() const { return env_id_; }
  int obs_dim() const { return obs_dim_; }
  const OnnxGraph& graph() const { return graph_; }
  const std::optional<VecNormalize>& obs_norm() const { return obs_norm_; }
  // The model's bytes as imported.
  const std::string& bytes() const { return bytes_; }

  // Normalises `obs` (obs_dim() raw values), evaluates the graph into stack buffers (heap ones
  // past 64 values) and calls f(std::span<const float> output values).
  template <typename F>
  void WithOutput(std::span<const float> obs, F f) const;

  // {"format": "xrl.onnx_teacher", "version", "env_id", "output", "output_kind" (`kind`),
  // "obs_norm" (VecNormalize's form or null), "onnx_base64" (the model bytes)}.
  nlohmann::json ToJson(std::string_view kind) const;

 private:
  static constexpr size_t kStackValues = 64;

  std::string env_id_;
  int obs_dim_ = 0;
  OnnxGraph graph_;
  std::optional<VecNormalize> obs_norm_;
  std::string bytes_;
};

// The saved form's fields, as OnnxTeacherGraph::ToJson wrote them (every key required, unknown
// keys refused; the bytes base64-decoded, obs_norm read but not yet checked against the env).
struct SavedOnnxTeacher {
  std::string env_id;
  std::string output;
  std::string output_kind;
  std::optional<VecNormalize> obs_norm;
  std::string bytes;
};
absl::StatusOr<SavedOnnxTeacher> ReadSavedOnnxTeacher(const nlohmann::json& j);

// The first of ReduceSum, ReduceLogSumExp, GatherElements that `graph` evaluates per call, or "":
// an output computed through one is a reduction over the actions (a log-probability, as the
// third output of Stable-Baselines3's export), not an action.
std::string LogProbabilityOp(const OnnxGraph& graph);

// True when `j` is an object whose "format" is "xrl.onnx_teacher".
bool IsSavedOnnxTeacher(const nlohmann::json& j);

template <typename F>
void OnnxTeacherGraph::WithOutput(std::span<const float> obs, F f) const {
  const size_t width = static_cast<size_t>(obs_dim_);
  const size_t n = static_cast<size_t>(graph_.output_size());
  std::array<float, kStackValues> x_stack, y_stack;
  std::vector<float> x_heap, y_heap;
  if (width > kStackValues) x_heap.resize(width);
  if (n > kStackValues) y_heap.resize(n);
  const std::span<float> x =
      width > kStackValues ? std::span<float>(x_heap) : std::span<float>(x_stack.data(), width);
  const std::span<float> y =
      n > kStackValues ? std::span<float>(y_heap) : std::span<float>(y_stack.data(), n);
  if (obs_norm_) {
    obs_norm_->Apply(obs, x);
  } else {
    std::copy(obs.begin(), obs.end(), x.begin());
  }
  const absl::Status s = graph_.Run(x, y);
  // Invariant: Load compiled the graph for obs_dim; shapes and indices are fixed.
  assert(s.ok());
  if (!s.ok()) std::fill(y.begin(), y.end(), 0.0f);
  f(std::span<const float>(y.data(), y.size()));
}

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_TEACHER_GRAPH_H_
