// GetRules' work, below the RPC layer: a SUCCEEDED job's model as rules (json, text, dot) or as a
// model file (onnx, c). Which formats a job offers depends on its kind and student; this unit is
// the one place that decides it. No gRPC: errors are absl::Status values naming the field.
#ifndef XRL_SERVER_RULES_EXPORT_H_
#define XRL_SERVER_RULES_EXPORT_H_

#include <string>

#include "absl/status/statusor.h"
#include "server/artifact_store.h"
#include "server/job_kind.h"

namespace xrl::server {

// The formats GetRules names: rules of a tree (json, text, dot) and model files (onnx, c).
enum class RulesFormat { kJson, kText, kDot, kOnnx, kC };

// A validated GetRules request.
struct RulesRequest {
  std::string id;  // the job; checked by ExportRules
  RulesFormat format = RulesFormat::kJson;
  std::string format_name = "json";  // as the client named it (echoed in the answer)
  std::string c_name;                // format c only; empty: <env>_<student>
};

// Parses `format` (empty: json) and checks `c_name` (only with format c, then a C identifier).
// INVALID_ARGUMENT naming format or c_name otherwise.
absl::StatusOr<RulesRequest> ParseRulesRequest(const std::string& id, const std::string& format,
                                               const std::string& c_name);

// What GetRules answers: text formats fill `content`, onnx fills `data`.
struct ExportedRules {
  std::string format = {};
  std::string content = {};
  std::string data = {};
};

// The export of job `request.id`, looked up with `lookup` (its artifact from `artifacts`):
// - onnx of a train job: the teacher as ONNX;
// - any format of a distill job of a discrete-action environment: rules of a tree (json, text,
//   dot), a tree or logistic regression as onnx or c;
// - json, text or dot of a regression tree (continuous actions).
// INVALID_ARGUMENT / NOT_FOUND / FAILED_PRECONDITION naming "id" for a missing, unknown,
// unfinished or wrong-kind job; FAILED_PRECONDITION for a student or format the job does not
// offer; DATA_LOSS when the stored artifact cannot be read back.
absl::StatusOr<ExportedRules> ExportRules(const RulesRequest& request, const JobLookup& lookup,
                                          const ArtifactStore& artifacts);

}  // namespace xrl::server

#endif  // XRL_SERVER_RULES_EXPORT_H_
