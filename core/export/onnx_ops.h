// The op kernels of xrl's ONNX interpreter (onnx_graph.h): which ai.onnx ops it supports, how a
// node's attributes are read, and each op's evaluation on float32/int64 tensors.
//
// Kernels write into a caller-owned output tensor and reuse its storage: evaluating a node again
// on inputs of the same shapes allocates nothing (the interpreter's per-decision path relies on
// it for every op that can depend on the observation).
#ifndef XRL_CORE_EXPORT_ONNX_OPS_H_
#define XRL_CORE_EXPORT_ONNX_OPS_H_

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/export/onnx_tensor.h"

namespace xrl::exports {

enum class OnnxOp {
  kAbs,
  kAdd,
  kArgMax,
  kCast,
  kClip,
  kConcat,
  kConstant,
  kConstantOfShape,
  kDiv,
  kElu,
  kExp,
  kExpand,
  kFlatten,
  kGather,
  kGatherElements,
  kGemm,
  kIdentity,
  kLeakyRelu,
  kLog,
  kLogSoftmax,
  kMatMul,
  kMul,
  kNeg,
  kPow,
  kReduceLogSumExp,
  kReduceMax,
  kReduceMean,
  kReduceSum,
  kRelu,
  kReshape,
  kShape,
  kSigmoid,
  kSlice,
  kSoftmax,
  kSqrt,
  kSqueeze,
  kSub,
  kTanh,
  kUnsqueeze,
};

// An activation applied in place after a Gemm or MatMul (the interpreter fuses them).
enum class OnnxActivation { kNone, kTanh, kRelu, kSigmoid };

// What the interpreter knows about one supported op.
struct OnnxOpInfo {
  const char* name;
  OnnxOp op;
  int min_inputs;
  int max_inputs;  // -1: any number
};

// The op named `op_type`, or nullptr when it is not supported.
const OnnxOpInfo* FindOnnxOp(const std::string& op_type);
// The supported ops' names, comma-separated, in alphabetical order.
const std::string& SupportedOnnxOps();

// One node's op and attributes, read once; defaults are the ONNX ones for `opset`.
struct OnnxNodeParams {
  OnnxOp op = OnnxOp::kIdentity;
  int64_t opset = 17;
  int64_t axis = 0;
  std::vector<int64_t> axes;  // Squeeze/Unsqueeze/Reduce* (attribute form), Slice (opset < 10)
  bool has_axes = false;
  std::vector<int64_t> starts, ends;  // Slice, opset < 10
  bool keepdims = true;
  bool select_last = false;
  bool allowzero = false;
  bool noop_with_empty_axes = false;
  bool trans_a = false;
  bool trans_b = false;
  float alpha = 1.0f;
  float beta = 1.0f;
  float clip_min = std::numeric_limits<float>::lowest();
  float clip_max = std::numeric_limits<float>::max();
  int64_t cast_to = 0;  // an onnx::TensorProto::DataType
  int64_t shape_start = 0;
  int64_t shape_end = std::numeric_limits<int64_t>::max();
  OnnxTensor value;  // Constant's value; ConstantOfShape's fill (one element)
  // Set by the interpreter's fusion, never read from a model: MatMul's input 2 is a bias added
  // with broadcasting, and Gemm/MatMul apply `activation` to their result.
  bool matmul_bias = false;
  OnnxActivation activation = OnnxActivation::kNone;
};

// Reads `node`'s attributes (op `info`, the model's ai.onnx `opset`), refusing attributes the op
// does not define or that have the wrong type. InvalidArgumentError with the attribute's name.
absl::StatusOr<OnnxNodeParams> ReadOnnxNodeParams(const onnx::NodeProto& node,
                                                  const OnnxOpInfo& info, int64_t opset);

// Reads an initializer or Constant value (FLOAT, INT64 or INT32 data, inline or raw, within the
// size limits). InvalidArgumentError naming `where`.
absl::StatusOr<OnnxTensor> ReadOnnxTensor(const onnx::TensorProto& t, const std::string& where);

// The inputs of op `op` (by position) that must be known without the observation: shapes, axes,
// slice bounds and gather indices. The interpreter requires them to fold to constants, so that
// every shape and index is fixed at compile time.
bool IsStaticOnnxInput(OnnxOp op, int input);

// Evaluates one node on `in` (nullptr for an omitted optional input) into `*out`, reusing its
// storage. InvalidArgumentError describing the problem (shapes, types, indices, axes) otherwise;
// the caller adds the node's name. `*out` must not be one of the inputs.
absl::Status EvalOnnxOp(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                        OnnxTensor* out);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_OPS_H_
