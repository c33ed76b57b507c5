// An interpreter of the ONNX ops MLP policies are exported with (onnx_ops.h lists them), for one
// observation at a time. Compile checks and sorts the graph once, keeps only the nodes the chosen
// output needs, folds everything that does not depend on the observation (Shape, Gather,
// Unsqueeze, Concat, ConstantOfShape, ... on static shapes) into constants and fuses Gemm/MatMul
// with a following bias Add and activation; Run then evaluates the remaining nodes into buffers
// reused from call to call.
#ifndef XRL_CORE_EXPORT_ONNX_GRAPH_H_
#define XRL_CORE_EXPORT_ONNX_GRAPH_H_

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/export/onnx_tensor.h"

namespace xrl::exports {

struct OnnxGraphOptions {
  // The graph output to compute; empty: the graph's first output.
  std::string output = "";
  // When the output is an ArgMax's result (possibly behind Cast, Reshape, Flatten, Squeeze,
  // Unsqueeze or Identity), compute the ArgMax's input instead: the scores the action is the
  // argmax of. Behind a Softmax, its input (the logits).
  bool scores_behind_argmax = false;
};

// Immutable after Compile; Run is thread-safe (each concurrent call takes its own buffers from a
// pool, so threads never wait on one another's evaluation).
class OnnxGraph {
 public:
  // Checks `model` (opset 7..21, domains, ops, attributes, initializers, the one float input of
  // width `obs_dim`), sorts its nodes (refusing dangling names and cycles), prunes, folds and
  // fuses (see above) and evaluates it once on a zero observation so that every shape error
  // surfaces here. InvalidArgumentError naming the node and op (or the input, output or
  // initializer); an unsupported op's error lists the supported ones.
  static absl::StatusOr<OnnxGraph> Compile(const onnx::ModelProto& model, int obs_dim,
                                           const OnnxGraphOptions& options);

  // The chosen graph output's name, and every graph output's (in the model's order).
  const std::string& output() const { return output_; }
  const std::vector<std::string>& graph_outputs() const { return graph_outputs_; }
  // The op type of the node computing what Run returns ("" for the input or a constant).
  const std::string& output_producer() const { return output_producer_; }
  // Whether Run returns the scores behind the output's ArgMax (options.scores_behind_argmax).
  bool follows_argmax() const { return follows_argmax_; }
  // What Run returns for every observation: its shape, element count and type.
  const std::vector<int64_t>& output_shape() const { return output_shape_; }
  int64_t output_size() const;
  bool output_is_int() const { return output_is_int_; }
  // Nodes evaluated per call (after pruning, folding and fusion) and in the model.
  int num_run_steps() const;
  int num_model_nodes() const { return num_model_nodes_; }
  // Whether a node of `op_type` ("ReduceSum") is among those evaluated per call (a fused step
  // counts as its first node's op).
  bool RunsOp(std::string_view op_type) const;

  // Writes the output for one observation (obs_dim values) into `out` (output_size() values;
  // int64 outputs converted to float). Allocates nothing once every pooled buffer has been used
  // once. Every shape and index is fixed by Compile's checks, so an error here is an xrl bug.
  absl::Status Run(std::span<const float> obs, std::span<float> out) const;
  // The same, as a tensor (allocates).
  absl::StatusOr<OnnxTensor> Run(std::span<const float> obs) const;

  struct Step;
  struct Workspace;
  struct Pool;

  OnnxGraph();
  OnnxGraph(OnnxGraph&&) noexcept;
  OnnxGraph& operator=(OnnxGraph&&) noexcept;
  ~OnnxGraph();

 private:
  friend class OnnxGraphCompiler;
  // Evaluates steps_ into a pooled workspace and calls f(result) on success.
  template <typename F>
  absl::Status Evaluate(std::span<const float> obs, F f) const;
  const OnnxTensor& Value(const Workspace& ws, int v) const;

  // Invariant: values are numbered; constants_[v] is set where is_constant_[v] (initializers,
  // Constant nodes and every folded node); the input is value input_; steps_ are in dependency
  // order, each writes one value that is not constant, and together they compute
  // output_value_.
  std::vector<OnnxTensor> constants_;
  std::vector<bool> is_constant_;
  int input_ = 0;
  std::vector<int64_t> input_shape_;
  int output_value_ = 0;
  std::vector<Step> steps_;
  std::string output_;
  std::vector<std::string> graph_outputs_;
  std::string output_producer_;
  bool follows_argmax_ = false;
  std::vector<int64_t> output_shape_;
  bool output_is_int_ = false;
  int num_model_nodes_ = 0;
  std::unique_ptr<Pool> pool_;
};

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_GRAPH_H_
