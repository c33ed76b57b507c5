#include "core/export/onnx_tensor.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace xrl::exports {

std::string OnnxShapeText(const std::vector<int64_t>& shape) {
  return absl::StrCat("[", absl::StrJoin(shape, ", "), "]");
}

absl::StatusOr<int64_t> OnnxCheckedSize(const std::vector<int64_t>& shape) {
  if (static_cast<int>(shape.size()) > kMaxOnnxRank) {
    return absl::InvalidArgumentError(
        absl::StrCat("rank ", shape.size(), " exceeds the limit ", kMaxOnnxRank));
  }
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) return absl::InvalidArgumentError(absl::StrCat("negative dimension ", d));
    if (d != 0 && n > kMaxOnnxTensorElements / d) {
      return absl::InvalidArgumentError(absl::StrCat(
          "shape ", OnnxShapeText(shape), " has more than ", kMaxOnnxTensorElements, " elements"));
    }
    n *= d;
  }
  if (n > kMaxOnnxTensorElements) {
    return absl::InvalidArgumentError(absl::StrCat(
        "shape ", OnnxShapeText(shape), " has more than ", kMaxOnnxTensorElements, " elements"));
  }
  return n;
}

}  // namespace xrl::exports
