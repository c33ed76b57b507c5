#include "core/export/onnx_policy.h"

#include <onnx/onnx_pb.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <cmath>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/export/onnx_graph.h"
#include "core/util/json_reader.h"

namespace xrl::exports {

struct OnnxPolicy::Impl {
  std::string env_id;
  int obs_dim = 0;
  int num_actions = 0;
  OnnxGraph graph;
  OnnxOutputKind kind = OnnxOutputKind::kLogits;
  std::optional<VecNormalize> obs_norm;
  std::string bytes;

  // Normalises `obs` and evaluates the graph into stack buffers (when small), then calls
  // f(the output's values).
  template <typename F>
  void WithOutput(std::span<const float> obs, F f) const;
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

// Observations and outputs this small live on the stack during a decision.
constexpr size_t kStackValues = 64;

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
  if (static_cast<int64_t>(bytes.size()) > kMaxOnnxPolicyBytes) {
    return absl::InvalidArgumentError(absl::StrCat("the ONNX model is ", bytes.size(),
                                                   " bytes; at most ", kMaxOnnxPolicyBytes,
                                                   " are accepted"));
  }
  if (env.continuous_actions() || env.num_actions() < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("env: ", env.id,
                     " has continuous actions; ONNX teachers need a discrete-action "
                     "environment"));
  }
  if (options.obs_norm) {
    if (absl::Status s = options.obs_norm->Validate(env.obs_dim()); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("obs_norm.", s.message()));
    }
  }
  onnx::ModelProto model;
  if (bytes.empty() || !model.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return absl::InvalidArgumentError(
        absl::StrCat("the ", bytes.size(),
                     " bytes are not an ONNX model (they do not parse as a ModelProto: "
                     "truncated, or not ONNX)"));
  }
  OnnxGraphOptions graph_options;
  graph_options.output = options.output;
  // An ArgMax output is read through its scores unless the user asked for the action itself.
  graph_options.scores_behind_argmax = options.output_kind == OnnxOutputKind::kAuto ||
                                       options.output_kind == OnnxOutputKind::kLogits;
  absl::StatusOr<OnnxGraph> graph = OnnxGraph::Compile(model, env.obs_dim(), graph_options);
  if (!graph.ok()) return graph.status();

  OnnxOutputKind kind = options.output_kind;
  if (kind == OnnxOutputKind::kAuto) kind = InferKind(*graph);
  const std::string where =
      absl::StrCat("output '", graph->output(), "' (", OnnxOutputKindName(kind),
                   graph->follows_argmax() ? ", read as the scores behind its ArgMax" : "", ")");
  const int64_t size = graph->output_size();
  if (kind == OnnxOutputKind::kAction) {
    if (size != 1) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": holds ", size, " values per observation; an action is one"));
    }
  } else {
    if (graph->output_is_int()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": is INT64; scores must be FLOAT (use output kind 'action')"));
    }
    if (size != env.num_actions()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": holds ", size, " values per observation; ", env.id, " has ",
                       env.num_actions(), " actions (must be equal)"));
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->env_id = env.id;
  impl->obs_dim = env.obs_dim();
  impl->num_actions = env.num_actions();
  impl->graph = *std::move(graph);
  impl->kind = kind;
  impl->obs_norm = std::move(options.obs_norm);
  impl->bytes = std::string(bytes);
  return OnnxPolicy(std::move(impl));
}

const std::string& OnnxPolicy::env_id() const { return impl_->env_id; }
int OnnxPolicy::obs_dim() const { return impl_->obs_dim; }
int OnnxPolicy::num_actions() const { return impl_->num_actions; }
const std::string& OnnxPolicy::output() const { return impl_->graph.output(); }
OnnxOutputKind OnnxPolicy::output_kind() const { return impl_->kind; }
const std::optional<VecNormalize>& OnnxPolicy::obs_norm() const { return impl_->obs_norm; }
const std::string& OnnxPolicy::model_bytes() const { return impl_->bytes; }

template <typename F>
void OnnxPolicy::Impl::WithOutput(std::span<const float> obs, F f) const {
  const size_t width = static_cast<size_t>(obs_dim);
  const size_t n = static_cast<size_t>(graph.output_size());
  std::array<float, kStackValues> x_stack, y_stack;
  std::vector<float> x_heap, y_heap;
  if (width > kStackValues) x_heap.resize(width);
  if (n > kStackValues) y_heap.resize(n);
  const std::span<float> x =
      width > kStackValues ? std::span<float>(x_heap) : std::span<float>(x_stack.data(), width);
  const std::span<float> y =
      n > kStackValues ? std::span<float>(y_heap) : std::span<float>(y_stack.data(), n);
  if (obs_norm) {
    obs_norm->Apply(obs, x);
  } else {
    std::copy(obs.begin(), obs.end(), x.begin());
  }
  const absl::Status s = graph.Run(x, y);
  // Invariant: FromBytes compiled the graph for obs_dim; shapes and indices are fixed.
  assert(s.ok());
  if (!s.ok()) std::fill(y.begin(), y.end(), 0.0f);
  f(std::span<const float>(y.data(), y.size()));
}

std::vector<float> OnnxPolicy::Evaluate(std::span<const float> obs) const {
  std::vector<float> out;
  impl_->WithOutput(obs, [&](std::span<const float> y) { out.assign(y.begin(), y.end()); });
  return out;
}

int OnnxPolicy::Act(std::span<const float> obs) const {
  int best = 0;
  impl_->WithOutput(obs, [&](std::span<const float> y) {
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
  impl_->WithOutput(obs, [&](std::span<const float> y) {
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
  impl_->WithOutput(obs, [&](std::span<const float> y) {
    for (size_t a = 0; a < logits.size(); ++a) {
      logits[a] = impl_->kind == OnnxOutputKind::kProbabilities
                      ? std::log(std::max(static_cast<double>(y[a]), 1e-300))
                      : static_cast<double>(y[a]);
    }
  });
  return true;
}

nlohmann::json OnnxPolicy::ToJson() const {
  return {{"format", "xrl.onnx_teacher"},
          {"version", kFormatVersion},
          {"env_id", impl_->env_id},
          {"output", output()},
          {"output_kind", OnnxOutputKindName(impl_->kind)},
          {"obs_norm", impl_->obs_norm ? impl_->obs_norm->ToJson() : nlohmann::json(nullptr)},
          {"onnx_base64", absl::Base64Escape(impl_->bytes)}};
}

absl::StatusOr<OnnxPolicy> OnnxPolicy::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader("xrl.onnx_teacher", kFormatVersion, "ONNX teacher");
  std::string env_id, kind_name, encoded;
  OnnxPolicyOptions options;
  r.Read("env_id", &env_id);
  r.Read("output", &options.output);
  r.Read("output_kind", &kind_name);
  r.Read("onnx_base64", &encoded);
  const nlohmann::json* norm = r.Find("obs_norm");
  if (r.ok() && norm == nullptr) r.Fail("obs_norm", "is required (null for none)");
  r.RejectUnknownKeys();
  if (!r.ok()) return r.status();
  absl::StatusOr<OnnxOutputKind> kind = ParseOnnxOutputKind(kind_name);
  if (!kind.ok()) return kind.status();
  options.output_kind = *kind;
  if (!norm->is_null()) {
    absl::StatusOr<VecNormalize> n = VecNormalize::FromJson(*norm);
    if (!n.ok()) return absl::InvalidArgumentError(absl::StrCat("obs_norm.", n.status().message()));
    options.obs_norm = *std::move(n);
  }
  std::string bytes;
  if (!absl::Base64Unescape(encoded, &bytes)) {
    return absl::InvalidArgumentError("onnx_base64: is not base64");
  }
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(env_id);
  if (!env.ok()) return env.status();
  return FromBytes(bytes, **env, std::move(options));
}

}  // namespace xrl::exports
