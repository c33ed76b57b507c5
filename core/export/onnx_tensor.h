// The values the ONNX interpreter (onnx_graph.h, onnx_ops.h) computes with, and its size limits.
#ifndef XRL_CORE_EXPORT_ONNX_TENSOR_H_
#define XRL_CORE_EXPORT_ONNX_TENSOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace xrl::exports {

// A dense row-major tensor of float32 or int64 values (shapes, indices, ArgMax results, Cast to
// an integer type). Only the vector of its type holds values.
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

// "[2, 3]".
std::string OnnxShapeText(const std::vector<int64_t>& shape);

// The element count of `shape`; InvalidArgumentError when the rank exceeds kMaxOnnxRank, a
// dimension is negative or the count exceeds kMaxOnnxTensorElements (checked as it grows, so no
// overflow).
absl::StatusOr<int64_t> OnnxCheckedSize(const std::vector<int64_t>& shape);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_TENSOR_H_
