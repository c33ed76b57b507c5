#include "core/export/teacher_export.h"

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/export/onnx_model.h"

namespace xrl::exports {
namespace {

void AddInitializer(onnx::GraphProto* g, const std::string& name, std::vector<int64_t> dims,
                    const std::vector<float>& values) {
  onnx::TensorProto* t = g->add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::FLOAT);
  for (int64_t d : dims) t->add_dims(d);
  for (float v : values) t->add_float_data(v);
}

onnx::NodeProto* AddNode(onnx::GraphProto* g, const std::string& op,
                         const std::vector<std::string>& inputs, const std::string& output) {
  onnx::NodeProto* n = g->add_node();
  n->set_op_type(op);
  n->set_name(output);
  for (const std::string& i : inputs) n->add_input(i);
  n->add_output(output);
  return n;
}

void SetType(onnx::ValueInfoProto* v, const std::string& name, int64_t width) {
  v->set_name(name);
  onnx::TypeProto_Tensor* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  t->mutable_shape()->add_dim()->set_dim_param("N");
  t->mutable_shape()->add_dim()->set_dim_value(width);
}

// What the graph ends with, per action space: the logits (argmax = the action), or the action
// mean clipped to the action box (GaussianPpoTeacher::Act).
template <rl::ActionSpace S>
struct TeacherGraphKind;

template <>
struct TeacherGraphKind<rl::Discrete> {
  static constexpr const char* kGraphName = "xrl_ppo_teacher";
  static constexpr const char* kTeacherTag = "ppo";
  static constexpr const char* kOutput = "logits";
  static std::string Doc(const std::string& env_id) {
    return absl::StrCat("xrl PPO teacher for ", env_id, ": argmax(logits) is its action");
  }
  // Nothing after the actor.
  static absl::Status AddHead(onnx::GraphProto*, const std::string&, const envs::EnvSpec&) {
    return absl::OkStatus();
  }
  static std::string ActorOutput() { return kOutput; }
};

template <>
struct TeacherGraphKind<rl::Box> {
  static constexpr const char* kGraphName = "xrl_gaussian_ppo_teacher";
  static constexpr const char* kTeacherTag = "gaussian_ppo";
  static constexpr const char* kOutput = "action";
  static std::string Doc(const std::string& env_id) {
    return absl::StrCat("xrl Gaussian PPO teacher for ", env_id,
                        ": the action, the Gaussian's mean clipped to the action box");
  }
  // Clip(mean, low, high). ONNX's Clip takes one interval, so every component of the action box
  // must share it (true of every registered environment); FailedPrecondition otherwise.
  static absl::Status AddHead(onnx::GraphProto* g, const std::string& actor_out,
                              const envs::EnvSpec& env) {
    const std::vector<float>& low = env.action_box.low;
    const std::vector<float>& high = env.action_box.high;
    for (size_t k = 1; k < low.size(); ++k) {
      if (low[k] != low[0] || high[k] != high[0]) {
        return absl::FailedPreconditionError(
            absl::StrCat(env.id,
                         "'s action components have different bounds; the ONNX export clips all of "
                         "them to one interval (Clip) and cannot express this box"));
      }
    }
    AddInitializer(g, "action_low", {}, {low[0]});
    AddInitializer(g, "action_high", {}, {high[0]});
    AddNode(g, "Clip", {actor_out, "action_low", "action_high"}, kOutput);
    return absl::OkStatus();
  }
  static std::string ActorOutput() { return "action_mean"; }
};

template <rl::ActionSpace S>
absl::StatusOr<std::string> PpoTeacherToOnnx(const rl::PpoTeacherBase<S>& teacher) {
  using Kind = TeacherGraphKind<S>;
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(teacher.env_id());
  if (!env.ok()) return env.status();
  onnx::ModelProto model;
  model.set_ir_version(kOnnxIrVersion);
  model.set_producer_name("xrl");
  model.set_producer_version(std::string(XrlVersion()));
  model.set_model_version(1);
  onnx::OperatorSetIdProto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  onnx::GraphProto* g = model.mutable_graph();
  g->set_name(Kind::kGraphName);
  g->set_doc_string(Kind::Doc(teacher.env_id()));
  SetType(g->add_input(), kObsInput, teacher.obs_dim());
  std::string x = kObsInput;
  if (const std::optional<rl::ObservationNormalizer>& norm = teacher.normalizer(); norm) {
    // clip((obs - mean) / sqrt(var + 1e-8), -clip, clip), as rl::ObservationNormalizer.
    std::vector<float> mean, scale;
    for (int i = 0; i < norm->stats().dim(); ++i) {
      mean.push_back(static_cast<float>(norm->stats().mean()[i]));
      scale.push_back(static_cast<float>(std::sqrt(norm->stats().var()[i] + 1e-8)));
    }
    AddInitializer(g, "obs_mean", {static_cast<int64_t>(mean.size())}, mean);
    AddInitializer(g, "obs_scale", {static_cast<int64_t>(scale.size())}, scale);
    AddInitializer(g, "obs_clip_min", {}, {static_cast<float>(-norm->clip())});
    AddInitializer(g, "obs_clip_max", {}, {static_cast<float>(norm->clip())});
    AddNode(g, "Sub", {x, "obs_mean"}, "obs_centred");
    AddNode(g, "Div", {"obs_centred", "obs_scale"}, "obs_scaled");
    AddNode(g, "Clip", {"obs_scaled", "obs_clip_min", "obs_clip_max"}, "obs_normalised");
    x = "obs_normalised";
  }
  const nn::Mlp& actor = teacher.actor();
  const std::vector<int>& sizes = actor.sizes();
  const int layers = static_cast<int>(sizes.size()) - 1;
  int offset = 0;
  for (int l = 0; l < layers; ++l) {
    const int in = sizes[l], out = sizes[l + 1];
    // Invariant (nn::Mlp): layer l's W (out x in, column-major) then its b, in params().
    std::vector<float> w(static_cast<size_t>(out) * in);
    for (int r = 0; r < out; ++r) {
      for (int c = 0; c < in; ++c)
        w[static_cast<size_t>(r) * in + c] = actor.params()[offset + c * out + r];
    }
    offset += out * in;
    std::vector<float> b(actor.params().data() + offset, actor.params().data() + offset + out);
    offset += out;
    const std::string wn = absl::StrCat("actor_w", l), bn = absl::StrCat("actor_b", l);
    AddInitializer(g, wn, {out, in}, w);
    AddInitializer(g, bn, {out}, b);
    const std::string y = l + 1 == layers ? Kind::ActorOutput() : absl::StrCat("actor_z", l);
    onnx::NodeProto* gemm = AddNode(g, "Gemm", {x, wn, bn}, y);
    onnx::AttributeProto* t = gemm->add_attribute();
    t->set_name("transB");
    t->set_type(onnx::AttributeProto::INT);
    t->set_i(1);
    x = y;
    if (l + 1 < layers) {
      const std::string a = absl::StrCat("actor_h", l);
      AddNode(g, actor.activation() == nn::Activation::kTanh ? "Tanh" : "Relu", {x}, a);
      x = a;
    }
  }
  if (absl::Status s = Kind::AddHead(g, Kind::ActorOutput(), **env); !s.ok()) return s;
  SetType(g->add_output(), Kind::kOutput, actor.output_dim());
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"env_id", teacher.env_id()},
           {"feature_names", nlohmann::json((*env)->observation_names).dump()},
           {"action_names", nlohmann::json((*env)->action_names).dump()},
           {"xrl_teacher", Kind::kTeacherTag},
           {"xrl_version", std::string(XrlVersion())}}) {
    onnx::StringStringEntryProto* e = model.add_metadata_props();
    e->set_key(key);
    e->set_value(value);
  }
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("the ONNX checker refused the export: ", e.what()));
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes)) return absl::InternalError("cannot serialise the model");
  return bytes;
}

}  // namespace

absl::StatusOr<std::string> TeacherToOnnx(const rl::PpoTeacher& teacher) {
  return PpoTeacherToOnnx<rl::Discrete>(teacher);
}

absl::StatusOr<std::string> TeacherToOnnx(const rl::GaussianPpoTeacher& teacher) {
  return PpoTeacherToOnnx<rl::Box>(teacher);
}

}  // namespace xrl::exports
