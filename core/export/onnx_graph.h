// An interpreter of the small ONNX op subset an MLP policy needs (see onnx_policy.h), for one
// observation at a time: the graph is checked and sorted once, then evaluated with Eigen.
#ifndef XRL_CORE_EXPORT_ONNX_GRAPH_H_
#define XRL_CORE_EXPORT_ONNX_GRAPH_H_

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace xrl::exports {

// A dense row-major tensor of float32 or (Reshape shapes, ArgMax results) int64 values.
struct OnnxTensor {
  std::vector<int64_t> shape;
  bool is_int = false;
  std::vector<float> f;    // !is_int: the values
  std::vector<int64_t> i;  // is_int: the values
  int64_t size() const {
    return is_int ? static_cast<int64_t>(i.size()) : static_cast<int64_t>(f.size());
  }
};

// Limits applied to every initializer and computed tensor, and to the graph.
inline constexpr int64_t kMaxOnnxTensorElements = int64_t{1} << 24;
inline constexpr int kMaxOnnxRank = 8;
inline constexpr int kMaxOnnxNodes = 4096;

// Immutable after Compile; Run is thread-safe.
class OnnxGraph {
 public:
  // Checks `model` (opset, domains, ops, attributes, initializers, the one float input of width
  // `obs_dim`), sorts its nodes (refusing dangling names and cycles) and evaluates it once on a
  // zero observation so that every shape error surfaces here. `output` names the graph output to
  // compute; empty: the first. InvalidArgumentError naming the node and op, or the input, output
  // or initializer.
  static absl::StatusOr<OnnxGraph> Compile(const onnx::ModelProto& model, int obs_dim,
                                           const std::string& output);

  // The computed output's name, and the op type of the node producing it ("" for a graph input or
  // initializer).
  const std::string& output() const { return output_; }
  const std::string& output_producer() const { return output_producer_; }

  // The output for one observation (obs_dim values). Every shape is fixed by Compile's check, so
  // an error here is an xrl bug.
  absl::StatusOr<OnnxTensor> Run(std::span<const float> obs) const;

  struct Step;

  OnnxGraph();
  OnnxGraph(OnnxGraph&&) noexcept;
  OnnxGraph& operator=(OnnxGraph&&) noexcept;
  ~OnnxGraph();

 private:
  // Invariant: values are numbered; constants_[v] is set for initializers (is_constant_[v]), the
  // input is value input_, steps_ are in dependency order and each writes one value.
  std::vector<OnnxTensor> constants_;
  std::vector<bool> is_constant_;
  int input_ = 0;
  std::vector<int64_t> input_shape_;
  int output_value_ = 0;
  std::vector<Step> steps_;
  std::string output_;
  std::string output_producer_;
};

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_GRAPH_H_
