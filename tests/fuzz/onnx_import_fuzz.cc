// ONNX teachers as `xrlctl teachers import` uploads them (serialised ModelProto bytes from any
// user). The first byte chooses: the environment (byte % number of environments, discrete ones
// first), the output kind (byte / 8 % 4: auto, logits, probabilities, action) and the graph
// output (byte / 32: 0 the default, k the k-th output when it exists); the rest is the model.
// Invariants: a model that imports acts on any observation of the environment's width with an
// action in range (the importer promises that every shape and index was checked at load): for a
// discrete environment an index, for a continuous one (OnnxContinuousPolicy) action_dim values
// within the action bounds, never NaN; and a graph that compiles runs without error on any
// observation.
#include <onnx/onnx_pb.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "core/envs/registry.h"
#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_graph.h"
#include "core/export/onnx_policy.h"

namespace {

void Check(bool ok) {
  if (!ok) std::abort();
}

constexpr float kProbes[] = {0.0f, -3.5f, 1e30f, -1e-30f, NAN};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::vector<const xrl::envs::EnvSpec*> envs;
  for (const xrl::envs::EnvSpec& e : xrl::envs::RegisteredEnvs()) envs.push_back(&e);
  for (const xrl::envs::EnvSpec& e : xrl::envs::ContinuousEnvs()) envs.push_back(&e);
  const xrl::envs::EnvSpec& env = *envs[data[0] % envs.size()];
  const int width = env.obs_dim();
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  xrl::exports::OnnxPolicyOptions options;
  options.output_kind = static_cast<xrl::exports::OnnxOutputKind>(data[0] / 8 % 4);
  onnx::ModelProto model;
  const bool parsed = model.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()));
  const int pick = data[0] / 32;
  if (parsed && model.has_graph() && pick > 0 && pick < model.graph().output_size()) {
    options.output = model.graph().output(pick).name();
  }

  if (parsed) {
    absl::StatusOr<xrl::exports::OnnxGraph> graph = xrl::exports::OnnxGraph::Compile(
        model, width, {.output = options.output, .scores_behind_argmax = pick % 2 == 0});
    if (graph.ok()) {
      std::vector<float> out(static_cast<size_t>(graph->output_size()));
      for (const float x : kProbes) {
        const std::vector<float> obs(static_cast<size_t>(width), x);
        Check(graph->Run(obs, out).ok());
      }
    } else {
      Check(!graph.status().message().empty());
    }
  }

  if (env.continuous_actions()) {
    absl::StatusOr<xrl::exports::OnnxContinuousPolicy> continuous =
        xrl::exports::OnnxContinuousPolicy::FromBytes(bytes, env, options);
    if (!continuous.ok()) {
      Check(!continuous.status().message().empty() && continuous.status().message().size() < 8192);
      return 0;
    }
    std::vector<float> action(static_cast<size_t>(continuous->action_dim()));
    for (const float x : kProbes) {
      const std::vector<float> obs(static_cast<size_t>(width), x);
      continuous->Act(obs, action);
      for (size_t k = 0; k < action.size(); ++k) {
        Check(action[k] >= env.action_box.low[k] && action[k] <= env.action_box.high[k]);
      }
    }
    return 0;
  }
  absl::StatusOr<xrl::exports::OnnxPolicy> policy =
      xrl::exports::OnnxPolicy::FromBytes(bytes, env, options);
  if (!policy.ok()) {
    // Unsupported-op errors list the supported ops: bounded, but longer than other messages.
    Check(!policy.status().message().empty() && policy.status().message().size() < 8192);
    return 0;
  }
  for (const float x : kProbes) {
    const std::vector<float> obs(static_cast<size_t>(width), x);
    const int a = policy->Act(obs);
    Check(a >= 0 && a < policy->num_actions());
  }
  return 0;
}
