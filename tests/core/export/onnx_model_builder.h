// A ModelProto written field by field in tests, as any ONNX writer would.
#ifndef XRL_TESTS_CORE_EXPORT_ONNX_MODEL_BUILDER_H_
#define XRL_TESTS_CORE_EXPORT_ONNX_MODEL_BUILDER_H_

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace xrl::exports {

class ModelBuilder {
 public:
  explicit ModelBuilder(int opset = 17) {
    model_.set_ir_version(8);
    onnx::OperatorSetIdProto* o = model_.add_opset_import();
    o->set_domain("");
    o->set_version(opset);
    model_.mutable_graph()->set_name("test");
  }
  // dims: -1 is a symbolic dimension.
  void Input(const std::string& name, std::vector<int64_t> dims,
             int32_t elem = onnx::TensorProto::FLOAT) {
    ValueInfo(model_.mutable_graph()->add_input(), name, dims, elem);
  }
  void Output(const std::string& name, int32_t elem = onnx::TensorProto::FLOAT) {
    ValueInfo(model_.mutable_graph()->add_output(), name, {}, elem);
  }
  void Init(const std::string& name, std::vector<int64_t> dims, std::vector<float> values) {
    onnx::TensorProto* t = model_.mutable_graph()->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) t->add_dims(d);
    for (float v : values) t->add_float_data(v);
  }
  void InitInt(const std::string& name, std::vector<int64_t> dims, std::vector<int64_t> values) {
    onnx::TensorProto* t = model_.mutable_graph()->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::INT64);
    for (int64_t d : dims) t->add_dims(d);
    for (int64_t v : values) t->add_int64_data(v);
  }
  onnx::NodeProto* Node(const std::string& op, std::vector<std::string> inputs,
                        const std::string& output, const std::string& name = "") {
    onnx::NodeProto* n = model_.mutable_graph()->add_node();
    n->set_op_type(op);
    n->set_name(name.empty() ? output + "_node" : name);
    for (const std::string& i : inputs) n->add_input(i);
    n->add_output(output);
    return n;
  }
  static void IntAttr(onnx::NodeProto* n, const std::string& name, int64_t v) {
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INT);
    a->set_i(v);
  }
  static void FloatAttr(onnx::NodeProto* n, const std::string& name, float v) {
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::FLOAT);
    a->set_f(v);
  }
  static void IntsAttr(onnx::NodeProto* n, const std::string& name, const std::vector<int64_t>& v) {
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INTS);
    for (int64_t x : v) a->add_ints(x);
  }
  // A Constant node writing a float tensor.
  onnx::NodeProto* Constant(const std::string& output, std::vector<int64_t> dims,
                            std::vector<float> values) {
    onnx::NodeProto* n = Node("Constant", {}, output);
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name("value");
    a->set_type(onnx::AttributeProto::TENSOR);
    onnx::TensorProto* t = a->mutable_t();
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) t->add_dims(d);
    for (float v : values) t->add_float_data(v);
    return n;
  }
  std::string Bytes() const { return model_.SerializeAsString(); }
  onnx::ModelProto& model() { return model_; }

 private:
  static void ValueInfo(onnx::ValueInfoProto* v, const std::string& name,
                        const std::vector<int64_t>& dims, int32_t elem) {
    v->set_name(name);
    onnx::TypeProto_Tensor* t = v->mutable_type()->mutable_tensor_type();
    t->set_elem_type(elem);
    if (dims.empty()) return;
    for (int64_t d : dims) {
      if (d < 0) {
        t->mutable_shape()->add_dim()->set_dim_param("N");
      } else {
        t->mutable_shape()->add_dim()->set_dim_value(d);
      }
    }
  }
  onnx::ModelProto model_;
};

}  // namespace xrl::exports

#endif  // XRL_TESTS_CORE_EXPORT_ONNX_MODEL_BUILDER_H_
