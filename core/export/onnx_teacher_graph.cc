#include "core/export/onnx_teacher_graph.h"

#include <onnx/onnx_pb.h>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/export/onnx_policy.h"
#include "core/util/json_reader.h"

namespace xrl::exports {

absl::StatusOr<OnnxTeacherGraph> OnnxTeacherGraph::Load(std::string_view bytes,
                                                        const envs::EnvSpec& env,
                                                        std::optional<VecNormalize> obs_norm,
                                                        const OnnxGraphOptions& options) {
  if (static_cast<int64_t>(bytes.size()) > kMaxOnnxPolicyBytes) {
    return absl::InvalidArgumentError(absl::StrCat("the ONNX model is ", bytes.size(),
                                                   " bytes; at most ", kMaxOnnxPolicyBytes,
                                                   " are accepted"));
  }
  if (obs_norm) {
    if (absl::Status s = obs_norm->Validate(env.obs_dim()); !s.ok()) {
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
  absl::StatusOr<OnnxGraph> graph = OnnxGraph::Compile(model, env.obs_dim(), options);
  if (!graph.ok()) return graph.status();
  OnnxTeacherGraph out;
  out.env_id_ = env.id;
  out.obs_dim_ = env.obs_dim();
  out.graph_ = *std::move(graph);
  out.obs_norm_ = std::move(obs_norm);
  out.bytes_ = std::string(bytes);
  return out;
}

nlohmann::json OnnxTeacherGraph::ToJson(std::string_view kind) const {
  return {{"format", "xrl.onnx_teacher"},
          {"version", kFormatVersion},
          {"env_id", env_id_},
          {"output", graph_.output()},
          {"output_kind", std::string(kind)},
          {"obs_norm", obs_norm_ ? obs_norm_->ToJson() : nlohmann::json(nullptr)},
          {"onnx_base64", absl::Base64Escape(bytes_)}};
}

std::string LogProbabilityOp(const OnnxGraph& graph) {
  for (std::string_view op : {"ReduceSum", "ReduceLogSumExp", "GatherElements"}) {
    if (graph.RunsOp(op)) return std::string(op);
  }
  return "";
}

bool IsSavedOnnxTeacher(const nlohmann::json& j) {
  return j.is_object() && j.contains("format") && j["format"] == "xrl.onnx_teacher";
}

absl::StatusOr<SavedOnnxTeacher> ReadSavedOnnxTeacher(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader("xrl.onnx_teacher", OnnxTeacherGraph::kFormatVersion, "ONNX teacher");
  SavedOnnxTeacher out;
  std::string encoded;
  r.Read("env_id", &out.env_id);
  r.Read("output", &out.output);
  r.Read("output_kind", &out.output_kind);
  r.Read("onnx_base64", &encoded);
  const nlohmann::json* norm = r.Find("obs_norm");
  if (r.ok() && norm == nullptr) r.Fail("obs_norm", "is required (null for none)");
  r.RejectUnknownKeys();
  if (!r.ok()) return r.status();
  if (!norm->is_null()) {
    absl::StatusOr<VecNormalize> n = VecNormalize::FromJson(*norm);
    if (!n.ok()) return absl::InvalidArgumentError(absl::StrCat("obs_norm.", n.status().message()));
    out.obs_norm = *std::move(n);
  }
  if (!absl::Base64Unescape(encoded, &out.bytes)) {
    return absl::InvalidArgumentError("onnx_base64: is not base64");
  }
  return out;
}

}  // namespace xrl::exports
