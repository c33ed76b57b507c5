#include "core/export/onnx_policy.h"

#include <onnx/onnx_pb.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/envs/registry.h"
#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_graph.h"
#include "core/export/onnx_teacher_graph.h"

namespace xrl::exports {

struct OnnxPolicy::Impl {
  int num_actions = 0;
  OnnxTeacherGraph model;
  OnnxOutputKind kind = OnnxOutputKind::kLogits;
};

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The kind an output has when the user did not say: the scores behind an ArgMax, its type, its
// producer, then its name.
OnnxOutputKind InferKind(const OnnxGraph& graph) {
  if (graph.follows_argmax()) return OnnxOutputKind::kLogits;
  if (graph.output_is_int()) return OnnxOutputKind::kAction;
  if (graph.output_producer() == "LogSoftmax") return OnnxOutputKind::kLogits;
  if (graph.output_producer() == "Softmax") return OnnxOutputKind::kProbabilities;
  const std::string name = Lower(graph.output());
  if (name.find("action") != std::string::npos && graph.output_size() == 1) {
    return OnnxOutputKind::kAction;
  }
  if (name.find("logit") != std::string::npos || name.find("log") != std::string::npos) {
    return OnnxOutputKind::kLogits;
  }
  if (name.find("prob") != std::string::npos) return OnnxOutputKind::kProbabilities;
  if (graph.output_size() == 1) return OnnxOutputKind::kAction;
  return OnnxOutputKind::kLogits;
}

// Why an output that InferKind read as one action index looks like something else: a value
// head or a log-probability (the second and third outputs of Stable-Baselines3's export); ""
// when it may be an action. Outputs named "...action..." are taken at their word.
std::string NotAnAction(const OnnxGraph& graph) {
  if (graph.output_is_int() || Lower(graph.output()).find("action") != std::string::npos) {
    return "";
  }
  if (const std::string op = LogProbabilityOp(graph); !op.empty()) {
    return absl::StrCat("it is computed through a ", op,
                        " (a reduction over the actions: a log-probability)");
  }
  const std::string& producer = graph.output_producer();
  if (producer == "Gemm" || producer == "MatMul") {
    return absl::StrCat("it is a float computed by a ", producer,
                        " (a linear head: a value or a score), not an index");
  }
  return "";
}

}  // namespace

const char* OnnxOutputKindName(OnnxOutputKind kind) {
  switch (kind) {
    case OnnxOutputKind::kAuto:
      return "auto";
    case OnnxOutputKind::kLogits:
      return "logits";
    case OnnxOutputKind::kProbabilities:
      return "probabilities";
    case OnnxOutputKind::kAction:
      return "action";
  }
  return "auto";
}

absl::StatusOr<OnnxOutputKind> ParseOnnxOutputKind(absl::string_view name) {
  for (OnnxOutputKind k : {OnnxOutputKind::kAuto, OnnxOutputKind::kLogits,
                           OnnxOutputKind::kProbabilities, OnnxOutputKind::kAction}) {
    if (name == OnnxOutputKindName(k)) return k;
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "output_kind = '", name, "' is not one of: auto, logits, probabilities, action"));
}

OnnxPolicy::OnnxPolicy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OnnxPolicy::OnnxPolicy(OnnxPolicy&&) noexcept = default;
OnnxPolicy& OnnxPolicy::operator=(OnnxPolicy&&) noexcept = default;
OnnxPolicy::~OnnxPolicy() = default;

absl::StatusOr<OnnxPolicy> OnnxPolicy::FromBytes(std::string_view bytes, const envs::EnvSpec& env,
                                                 OnnxPolicyOptions options) {
  if (env.continuous_actions() || env.num_actions() < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("env: ", env.id,
                     " has continuous actions; its ONNX teachers are OnnxContinuousPolicy "
                     "(SavedPolicyFromJson<rl::Box>)"));
  }
  OnnxGraphOptions graph_options;
  graph_options.output = options.output;
  // An ArgMax output is read through its scores unless the user asked for the action itself.
  graph_options.scores_behind_argmax = options.output_kind == OnnxOutputKind::kAuto ||
                                       options.output_kind == OnnxOutputKind::kLogits;
  absl::StatusOr<OnnxTeacherGraph> model =
      OnnxTeacherGraph::Load(bytes, env, std::move(options.obs_norm), graph_options);
  if (!model.ok()) return model.status();
  const OnnxGraph& graph = model->graph();

  OnnxOutputKind kind = options.output_kind;
  if (kind == OnnxOutputKind::kAuto) kind = InferKind(graph);
  const std::string where =
      absl::StrCat("output '", graph.output(), "' (", OnnxOutputKindName(kind),
                   graph.follows_argmax() ? ", read as the scores behind its ArgMax" : "", ")");
  const int64_t size = graph.output_size();
  if (kind == OnnxOutputKind::kAction) {
    if (size != 1) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": holds ", size, " values per observation; an action is one"));
    }
    if (options.output_kind == OnnxOutputKind::kAuto) {
      if (const std::string why = NotAnAction(graph); !why.empty()) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, ": holds one value per observation, but ", why,
            "; a teacher is read from its action, logits or probabilities output (the graph's "
            "outputs: ",
            absl::StrJoin(graph.graph_outputs(), ", "),
            "; a Stable-Baselines3 export's action is the first). Say output kind 'action' to "
            "read it as an action index anyway"));
      }
    }
  } else {
    if (graph.output_is_int()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": is INT64; scores must be FLOAT (use output kind 'action')"));
    }
    if (size != env.num_actions()) {
      const std::string op = LogProbabilityOp(graph);
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": holds ", size, " values per observation; ", env.id, " has ", env.num_actions(),
          " actions (must be equal)",
          op.empty() ? ""
                     : absl::StrCat("; it is computed through a ", op,
                                    ", as a log-probability of the chosen action is: read the "
                                    "policy from its action or logits output")));
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->num_actions = env.num_actions();
  impl->model = *std::move(model);
  impl->kind = kind;
  return OnnxPolicy(std::move(impl));
}

const std::string& OnnxPolicy::env_id() const { return impl_->model.env_id(); }
int OnnxPolicy::obs_dim() const { return impl_->model.obs_dim(); }
int OnnxPolicy::num_actions() const { return impl_->num_actions; }
const std::string& OnnxPolicy::output() const { return impl_->model.graph().output(); }
OnnxOutputKind OnnxPolicy::output_kind() const { return impl_->kind; }
const std::optional<VecNormalize>& OnnxPolicy::obs_norm() const { return impl_->model.obs_norm(); }
const std::string& OnnxPolicy::model_bytes() const { return impl_->model.bytes(); }

std::vector<float> OnnxPolicy::Evaluate(std::span<const float> obs) const {
  std::vector<float> out;
  impl_->model.WithOutput(obs, [&](std::span<const float> y) { out.assign(y.begin(), y.end()); });
  return out;
}

int OnnxPolicy::Act(std::span<const float> obs) const {
  int best = 0;
  impl_->model.WithOutput(obs, [&](std::span<const float> y) {
    if (impl_->kind == OnnxOutputKind::kAction) {
      const float a = y[0];
      if (!(a >= 0.0f)) return;
      best = static_cast<int>(std::min(std::floor(a), static_cast<float>(impl_->num_actions - 1)));
      return;
    }
    for (int a = 1; a < impl_->num_actions; ++a) {
      if (y[static_cast<size_t>(a)] > y[static_cast<size_t>(best)]) best = a;
    }
  });
  return best;
}

void OnnxPolicy::ActionProbabilities(std::span<const float> obs, std::span<double> probs) const {
  if (impl_->kind == OnnxOutputKind::kAction) {
    rl::Policy::ActionProbabilities(obs, probs);
    return;
  }
  impl_->model.WithOutput(obs, [&](std::span<const float> y) {
    if (impl_->kind == OnnxOutputKind::kProbabilities) {
      for (size_t a = 0; a < probs.size(); ++a) probs[a] = y[a];
      return;
    }
    const double mx = *std::max_element(y.begin(), y.end());
    double sum = 0.0;
    for (size_t a = 0; a < probs.size(); ++a) sum += probs[a] = std::exp(y[a] - mx);
    for (double& p : probs) p /= sum;
  });
}

bool OnnxPolicy::ActionLogits(std::span<const float> obs, std::span<double> logits) const {
  if (impl_->kind == OnnxOutputKind::kAction) return false;
  impl_->model.WithOutput(obs, [&](std::span<const float> y) {
    for (size_t a = 0; a < logits.size(); ++a) {
      logits[a] = impl_->kind == OnnxOutputKind::kProbabilities
                      ? std::log(std::max(static_cast<double>(y[a]), 1e-300))
                      : static_cast<double>(y[a]);
    }
  });
  return true;
}

nlohmann::json OnnxPolicy::ToJson() const {
  return impl_->model.ToJson(OnnxOutputKindName(impl_->kind));
}

template <typename Policy>
absl::StatusOr<Policy> OnnxTeacherFromJson(const nlohmann::json& j) {
  absl::StatusOr<SavedOnnxTeacher> saved = ReadSavedOnnxTeacher(j);
  if (!saved.ok()) return saved.status();
  absl::StatusOr<OnnxOutputKind> kind = ParseOnnxOutputKind(saved->output_kind);
  if (!kind.ok()) return kind.status();
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(saved->env_id);
  if (!env.ok()) return env.status();
  return Policy::FromBytes(
      saved->bytes, **env,
      {.output = saved->output, .output_kind = *kind, .obs_norm = saved->obs_norm});
}
template absl::StatusOr<OnnxPolicy> OnnxTeacherFromJson<OnnxPolicy>(const nlohmann::json& j);
template absl::StatusOr<OnnxContinuousPolicy> OnnxTeacherFromJson<OnnxContinuousPolicy>(
    const nlohmann::json& j);

absl::StatusOr<OnnxPolicy> OnnxPolicy::FromJson(const nlohmann::json& j) {
  return OnnxTeacherFromJson<OnnxPolicy>(j);
}

}  // namespace xrl::exports
