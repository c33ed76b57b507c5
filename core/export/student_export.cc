#include "core/export/student_export.h"

#include "absl/strings/str_cat.h"
#include "core/export/c_export.h"
#include "core/export/onnx_export.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"

namespace xrl::exports {

absl::StatusOr<ExportFormat> ParseExportFormat(absl::string_view format) {
  if (format == "onnx") return ExportFormat::kOnnx;
  if (format == "c") return ExportFormat::kC;
  return absl::InvalidArgumentError(absl::StrCat("format: '", format, "' is not one of: onnx, c"));
}

absl::string_view FileExtension(ExportFormat format) {
  return format == ExportFormat::kOnnx ? ".onnx" : ".c";
}

absl::StatusOr<std::string> ExportStudent(const rl::Policy& student, ExportFormat format,
                                          absl::string_view c_name) {
  if (const auto* tree = dynamic_cast<const students::DecisionTree*>(&student)) {
    return format == ExportFormat::kOnnx ? TreeToOnnx(*tree) : TreeToC(*tree, c_name);
  }
  if (const auto* logreg = dynamic_cast<const students::LogisticRegression*>(&student)) {
    return format == ExportFormat::kOnnx ? LogRegToOnnx(*logreg) : LogRegToC(*logreg, c_name);
  }
  return absl::FailedPreconditionError(
      "only decision trees and logistic regressions are exported as ONNX or C");
}

}  // namespace xrl::exports
