#include "core/export/onnx_policy.h"

#include <onnx/onnx_pb.h>

#include <algorithm>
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
};

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The kind an output has when the user did not say: its type, its producer, then its name.
OnnxOutputKind InferKind(const OnnxGraph& graph, const OnnxTensor& sample) {
  if (sample.is_int) return OnnxOutputKind::kAction;
  if (graph.output_producer() == "LogSoftmax") return OnnxOutputKind::kLogits;
  if (graph.output_producer() == "Softmax") return OnnxOutputKind::kProbabilities;
  const std::string name = Lower(graph.output());
  if (name.find("action") != std::string::npos && sample.size() == 1) {
    return OnnxOutputKind::kAction;
  }
  if (name.find("logit") != std::string::npos || name.find("log") != std::string::npos) {
    return OnnxOutputKind::kLogits;
  }
  if (name.find("prob") != std::string::npos) return OnnxOutputKind::kProbabilities;
  if (sample.size() == 1) return OnnxOutputKind::kAction;
  return OnnxOutputKind::kLogits;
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
  absl::StatusOr<OnnxGraph> graph = OnnxGraph::Compile(model, env.obs_dim(), options.output);
  if (!graph.ok()) return graph.status();
  const std::vector<float> zeros(static_cast<size_t>(env.obs_dim()), 0.0f);
  absl::StatusOr<OnnxTensor> sample = graph->Run(zeros);
  if (!sample.ok()) return sample.status();

  OnnxOutputKind kind = options.output_kind;
  if (kind == OnnxOutputKind::kAuto) kind = InferKind(*graph, *sample);
  const std::string where =
      absl::StrCat("output '", graph->output(), "' (", OnnxOutputKindName(kind), ")");
  if (kind == OnnxOutputKind::kAction) {
    if (sample->size() != 1) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": holds ", sample->size(),
                                                     " values per observation; an action is one"));
    }
  } else {
    if (sample->is_int) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": is INT64; scores must be FLOAT (use output kind 'action')"));
    }
    if (sample->size() != env.num_actions()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": holds ", sample->size(), " values per observation; ", env.id,
                       " has ", env.num_actions(), " actions (must be equal)"));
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

std::vector<float> OnnxPolicy::Evaluate(std::span<const float> obs) const {
  std::vector<float> x(obs.begin(), obs.end());
  if (impl_->obs_norm) impl_->obs_norm->Apply(obs, x);
  absl::StatusOr<OnnxTensor> y = impl_->graph.Run(x);
  // Invariant: FromBytes evaluated the graph once; shapes do not depend on the values.
  assert(y.ok());
  if (!y.ok()) return std::vector<float>(static_cast<size_t>(impl_->num_actions), 0.0f);
  if (y->is_int) return {static_cast<float>(y->i[0])};
  return std::move(y->f);
}

int OnnxPolicy::Act(std::span<const float> obs) const {
  const std::vector<float> y = Evaluate(obs);
  if (impl_->kind == OnnxOutputKind::kAction) {
    const float a = y[0];
    if (!(a >= 0.0f)) return 0;
    return static_cast<int>(std::min(std::floor(a), static_cast<float>(impl_->num_actions - 1)));
  }
  int best = 0;
  for (int a = 1; a < impl_->num_actions; ++a) {
    if (y[static_cast<size_t>(a)] > y[static_cast<size_t>(best)]) best = a;
  }
  return best;
}

void OnnxPolicy::ActionProbabilities(std::span<const float> obs, std::span<double> probs) const {
  if (impl_->kind == OnnxOutputKind::kAction) {
    rl::Policy::ActionProbabilities(obs, probs);
    return;
  }
  const std::vector<float> y = Evaluate(obs);
  if (impl_->kind == OnnxOutputKind::kProbabilities) {
    for (size_t a = 0; a < probs.size(); ++a) probs[a] = y[a];
    return;
  }
  const double mx = *std::max_element(y.begin(), y.end());
  double sum = 0.0;
  for (size_t a = 0; a < probs.size(); ++a) sum += probs[a] = std::exp(y[a] - mx);
  for (double& p : probs) p /= sum;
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
