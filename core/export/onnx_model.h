// What every ONNX export of xrl shares: IR and opset versions, the graph around one ai.onnx.ml
// classifier node (input "obs" float [N, F]; outputs "label" int64 [N] and "probabilities" float
// [N, C]), the metadata, the ONNX checker and deterministic serialisation.
#ifndef XRL_CORE_EXPORT_ONNX_MODEL_H_
#define XRL_CORE_EXPORT_ONNX_MODEL_H_

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/envs/env_spec.h"

namespace xrl::exports {

// What Debian 12's ONNX 1.12 supports: IR version 8, opsets ai.onnx 17 and ai.onnx.ml 3.
inline constexpr int64_t kOnnxIrVersion = 8;
inline constexpr int64_t kOnnxOpset = 17;
inline constexpr int64_t kOnnxMlOpset = 3;
inline constexpr char kOnnxMlDomain[] = "ai.onnx.ml";

// The graph's input and output names.
inline constexpr char kObsInput[] = "obs";
inline constexpr char kLabelOutput[] = "label";
inline constexpr char kProbabilitiesOutput[] = "probabilities";

// xrl's version (the CMake project's), as written in exports.
absl::string_view XrlVersion();

// A model around `node` (an ai.onnx.ml classifier reading kObsInput and writing kLabelOutput and
// kProbabilitiesOutput, with num_classes classes), for an environment: metadata_props "env_id",
// "feature_names" and "action_names" (JSON arrays of the registry's names), "xrl_student"
// (`student`), "xrl_version", plus `doc` as the graph's doc_string. The ONNX C++ checker runs on
// the model: InternalError with its message when it refuses (an xrl bug). The bytes are the
// serialised ModelProto; the same inputs give the same bytes.
absl::StatusOr<std::string> SerializeClassifierModel(const envs::EnvSpec& env,
                                                     absl::string_view student, int num_classes,
                                                     onnx::NodeProto node, absl::string_view doc);

// Attribute helpers for building the classifier nodes.
void AddIntsAttribute(onnx::NodeProto* node, const std::string& name,
                      const std::vector<int64_t>& values);
void AddFloatsAttribute(onnx::NodeProto* node, const std::string& name,
                        const std::vector<float>& values);
void AddStringsAttribute(onnx::NodeProto* node, const std::string& name,
                         const std::vector<std::string>& values);
void AddStringAttribute(onnx::NodeProto* node, const std::string& name, const std::string& value);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_MODEL_H_
