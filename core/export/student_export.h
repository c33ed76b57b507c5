// A student in one of the deployable formats (ONNX or C), whichever kind of student it is: the
// entry point of GetRules and the report bundle.
#ifndef XRL_CORE_EXPORT_STUDENT_EXPORT_H_
#define XRL_CORE_EXPORT_STUDENT_EXPORT_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/rl/policy.h"

namespace xrl::exports {

enum class ExportFormat {
  kOnnx,  // onnx_export.h: a serialised ModelProto (binary)
  kC,     // c_export.h: C99 source text
};

// "onnx" or "c"; InvalidArgumentError naming the allowed values otherwise.
absl::StatusOr<ExportFormat> ParseExportFormat(absl::string_view format);
// ".onnx" or ".c".
absl::string_view FileExtension(ExportFormat format);

// `student` is a students::DecisionTree or a students::LogisticRegression (FailedPreconditionError
// for any other policy, e.g. a teacher). `c_name` names the C function (xrl_policy_<c_name>; see
// TreeToC), unused for ONNX. Errors as TreeToOnnx / LogRegToOnnx / TreeToC / LogRegToC.
absl::StatusOr<std::string> ExportStudent(const rl::Policy& student, ExportFormat format,
                                          absl::string_view c_name);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_STUDENT_EXPORT_H_
