#include "core/export/onnx_continuous_policy.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/export/onnx_teacher_graph.h"

namespace xrl::exports {

struct OnnxContinuousPolicy::Impl {
  OnnxTeacherGraph model;
  std::vector<float> low;
  std::vector<float> high;
};

OnnxContinuousPolicy::OnnxContinuousPolicy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OnnxContinuousPolicy::OnnxContinuousPolicy(OnnxContinuousPolicy&&) noexcept = default;
OnnxContinuousPolicy& OnnxContinuousPolicy::operator=(OnnxContinuousPolicy&&) noexcept = default;
OnnxContinuousPolicy::~OnnxContinuousPolicy() = default;

absl::StatusOr<OnnxContinuousPolicy> OnnxContinuousPolicy::FromBytes(std::string_view bytes,
                                                                     const envs::EnvSpec& env,
                                                                     OnnxPolicyOptions options) {
  if (!env.continuous_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat("env: ", env.id,
                     " has discrete actions; its ONNX teachers are OnnxPolicy (logits, "
                     "probabilities or an action index)"));
  }
  if (options.output_kind != OnnxOutputKind::kAuto &&
      options.output_kind != OnnxOutputKind::kAction) {
    return absl::InvalidArgumentError(
        absl::StrCat("output_kind = '", OnnxOutputKindName(options.output_kind), "': ", env.id,
                     " has continuous actions, whose output is the action itself: 'auto' or "
                     "'action'"));
  }
  absl::StatusOr<OnnxTeacherGraph> model =
      OnnxTeacherGraph::Load(bytes, env, std::move(options.obs_norm),
                             {.output = options.output, .scores_behind_argmax = false});
  if (!model.ok()) return model.status();
  const OnnxGraph& graph = model->graph();
  const std::string where = absl::StrCat("output '", graph.output(), "' (action)");
  if (graph.output_is_int()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": is INT64; a continuous action is FLOAT"));
  }
  if (graph.output_size() != env.action_dim()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": holds ", graph.output_size(), " values per observation; ", env.id,
                     "'s actions have ", env.action_dim(), " components (must be equal)"));
  }
  if (options.output_kind == OnnxOutputKind::kAuto) {
    std::string name = graph.output();
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string op = LogProbabilityOp(graph);
    if (!op.empty() && name.find("action") == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": is computed through a ", op,
          " (a reduction: a log-probability, not an action); a teacher is read from its action "
          "output (the graph's outputs: ",
          absl::StrJoin(graph.graph_outputs(), ", "),
          "; a Stable-Baselines3 export's action is the first). Say output kind 'action' to read "
          "it as the action anyway"));
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->model = *std::move(model);
  impl->low = env.action_box.low;
  impl->high = env.action_box.high;
  return OnnxContinuousPolicy(std::move(impl));
}

const std::string& OnnxContinuousPolicy::env_id() const { return impl_->model.env_id(); }
int OnnxContinuousPolicy::obs_dim() const { return impl_->model.obs_dim(); }
int OnnxContinuousPolicy::action_dim() const { return static_cast<int>(impl_->low.size()); }
const std::string& OnnxContinuousPolicy::output() const { return impl_->model.graph().output(); }
OnnxOutputKind OnnxContinuousPolicy::output_kind() const { return OnnxOutputKind::kAction; }
const std::optional<VecNormalize>& OnnxContinuousPolicy::obs_norm() const {
  return impl_->model.obs_norm();
}
const std::string& OnnxContinuousPolicy::model_bytes() const { return impl_->model.bytes(); }

void OnnxContinuousPolicy::Act(std::span<const float> obs, std::span<float> action) const {
  impl_->model.WithOutput(obs, [&](std::span<const float> y) {
    for (size_t k = 0; k < action.size(); ++k) {
      const float lo = impl_->low[k], hi = impl_->high[k];
      action[k] = std::isnan(y[k]) ? 0.5f * (lo + hi) : std::clamp(y[k], lo, hi);
    }
  });
}

std::vector<float> OnnxContinuousPolicy::Evaluate(std::span<const float> obs) const {
  std::vector<float> out;
  impl_->model.WithOutput(obs, [&](std::span<const float> y) { out.assign(y.begin(), y.end()); });
  return out;
}

nlohmann::json OnnxContinuousPolicy::ToJson() const {
  return impl_->model.ToJson(OnnxOutputKindName(OnnxOutputKind::kAction));
}

absl::StatusOr<OnnxContinuousPolicy> OnnxContinuousPolicy::FromJson(const nlohmann::json& j) {
  return OnnxTeacherFromJson<OnnxContinuousPolicy>(j);
}

}  // namespace xrl::exports
