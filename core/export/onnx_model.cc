#include "core/export/onnx_model.h"

#include <onnx/checker.h>

#include <exception>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"

#ifndef XRL_VERSION
#error "XRL_VERSION must be defined by the build (core/CMakeLists.txt)"
#endif

namespace xrl::exports {
namespace {

// A tensor type float/int64 of shape [N] or [N, width] ("N" symbolic: the batch).
void SetTensorType(onnx::ValueInfoProto* value, int32_t elem_type, int64_t width) {
  onnx::TypeProto_Tensor* tensor = value->mutable_type()->mutable_tensor_type();
  tensor->set_elem_type(elem_type);
  onnx::TensorShapeProto* shape = tensor->mutable_shape();
  shape->add_dim()->set_dim_param("N");
  if (width > 0) shape->add_dim()->set_dim_value(width);
}

void AddMetadata(onnx::ModelProto* model, const std::string& key, const std::string& value) {
  onnx::StringStringEntryProto* entry = model->add_metadata_props();
  entry->set_key(key);
  entry->set_value(value);
}

}  // namespace

absl::string_view XrlVersion() { return XRL_VERSION; }

absl::StatusOr<std::string> SerializeClassifierModel(const envs::EnvSpec& env,
                                                     absl::string_view student, int num_classes,
                                                     onnx::NodeProto node, absl::string_view doc) {
  onnx::ModelProto model;
  model.set_ir_version(kOnnxIrVersion);
  model.set_producer_name("xrl");
  model.set_producer_version(std::string(XrlVersion()));
  model.set_model_version(1);
  onnx::OperatorSetIdProto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  opset = model.add_opset_import();
  opset->set_domain(kOnnxMlDomain);
  opset->set_version(kOnnxMlOpset);

  onnx::GraphProto* graph = model.mutable_graph();
  graph->set_name(absl::StrCat("xrl_", student));
  graph->set_doc_string(std::string(doc));
  *graph->add_node() = std::move(node);
  onnx::ValueInfoProto* input = graph->add_input();
  input->set_name(kObsInput);
  SetTensorType(input, onnx::TensorProto::FLOAT, env.obs_dim());
  onnx::ValueInfoProto* label = graph->add_output();
  label->set_name(kLabelOutput);
  SetTensorType(label, onnx::TensorProto::INT64, 0);
  onnx::ValueInfoProto* probabilities = graph->add_output();
  probabilities->set_name(kProbabilitiesOutput);
  SetTensorType(probabilities, onnx::TensorProto::FLOAT, num_classes);

  AddMetadata(&model, "env_id", env.id);
  AddMetadata(&model, "feature_names", nlohmann::json(env.observation_names).dump());
  AddMetadata(&model, "action_names", nlohmann::json(env.action_names).dump());
  AddMetadata(&model, "xrl_student", std::string(student));
  AddMetadata(&model, "xrl_version", std::string(XrlVersion()));

  // The checker reports by exception (onnx::checker::ValidationError); none leaves this module.
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("the ONNX checker refused the export: ", e.what()));
  }
  std::string bytes;
  // Invariant: ModelProto has no map fields, so the serialisation is deterministic.
  if (!model.SerializeToString(&bytes)) {
    return absl::InternalError("cannot serialise the ONNX model");
  }
  return bytes;
}

void AddIntsAttribute(onnx::NodeProto* node, const std::string& name,
                      const std::vector<int64_t>& values) {
  onnx::AttributeProto* a = node->add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INTS);
  for (int64_t v : values) a->add_ints(v);
}

void AddFloatsAttribute(onnx::NodeProto* node, const std::string& name,
                        const std::vector<float>& values) {
  onnx::AttributeProto* a = node->add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::FLOATS);
  for (float v : values) a->add_floats(v);
}

void AddStringsAttribute(onnx::NodeProto* node, const std::string& name,
                         const std::vector<std::string>& values) {
  onnx::AttributeProto* a = node->add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::STRINGS);
  for (const std::string& v : values) a->add_strings(v);
}

void AddStringAttribute(onnx::NodeProto* node, const std::string& name, const std::string& value) {
  onnx::AttributeProto* a = node->add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::STRING);
  a->set_s(value);
}

}  // namespace xrl::exports
