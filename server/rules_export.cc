#include "server/rules_export.h"

#include <memory>

#include "absl/strings/str_cat.h"
#include "core/explain/tree_export.h"
#include "core/export/c_export.h"
#include "core/export/student_export.h"
#include "core/export/teacher_export.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/ppo_teacher.h"
#include "core/students/policy_file.h"
#include "core/students/tree.h"
#include "server/jobs/common.h"
#include "server/proto_convert.h"

namespace xrl::server {
namespace {

bool IsRules(RulesFormat format) {
  return format == RulesFormat::kJson || format == RulesFormat::kText ||
         format == RulesFormat::kDot;
}

// Rules of `tree` (a DecisionTree or a RegressionTree) in a rules format.
template <typename Tree>
std::string RenderRules(const Tree& tree, RulesFormat format) {
  switch (format) {
    case RulesFormat::kJson:
      return explain::TreeRulesJson(tree).dump(2);
    case RulesFormat::kText:
      return explain::TreeRulesText(tree, 6, /*action_names=*/true);
    case RulesFormat::kDot:
      return explain::TreeDot(tree);
    case RulesFormat::kOnnx:
    case RulesFormat::kC:
      break;
  }
  return "";
}

// Trees of either split type have rules.
bool HasRules(v1::Student student) {
  return student == v1::STUDENT_TREE || student == v1::STUDENT_OBLIQUE;
}

// onnx and c are written for axis-aligned splits only.
absl::Status ObliqueNotExported(const JobRecord& job, const RulesRequest& request) {
  return absl::FailedPreconditionError(
      absl::StrCat("format: '", request.format_name,
                   "' is not built for oblique trees yet (onnx and c export "
                   "axis-aligned trees only); job ",
                   job.id, "'s oblique tree has json, text and dot"));
}

absl::Status NotExportable(const std::string& id, const absl::Status& why) {
  return absl::DataLossError(
      absl::StrCat("artifact of job ", id, " cannot be exported: ", why.message()));
}

// The ONNX model of the saved `Teacher` (PpoTeacher or GaussianPpoTeacher) `artifact`.
template <typename Teacher>
absl::StatusOr<std::string> TeacherBytes(const nlohmann::json& artifact) {
  absl::StatusOr<Teacher> teacher = Teacher::FromJson(artifact);
  if (!teacher.ok()) return teacher.status();
  return exports::TeacherToOnnx(*teacher);
}

// onnx of a train job: the teacher (discrete or Gaussian) in the op subset ImportTeacher reads.
absl::StatusOr<ExportedRules> TeacherOnnx(const JobRecord& job, const ArtifactStore& artifacts) {
  absl::StatusOr<nlohmann::json> artifact = artifacts.Read(job.id);
  if (!artifact.ok()) return artifact.status();
  absl::StatusOr<std::string> bytes = jobs::IsContinuousEnv(job.spec.train().env_id())
                                          ? TeacherBytes<rl::GaussianPpoTeacher>(*artifact)
                                          : TeacherBytes<rl::PpoTeacher>(*artifact);
  if (absl::IsFailedPrecondition(bytes.status())) return bytes.status();
  if (!bytes.ok()) return NotExportable(job.id, bytes.status());
  return ExportedRules{.format = "onnx", .data = *std::move(bytes)};
}

// A distill job of a continuous-action environment: a regression tree's rules.
absl::StatusOr<ExportedRules> RegressionRules(const JobRecord& job, const RulesRequest& request,
                                              const ArtifactStore& artifacts) {
  const v1::Student student = job.spec.distill().student();
  if (student == v1::STUDENT_OBLIQUE && !IsRules(request.format)) {
    return ObliqueNotExported(job, request);
  }
  if (!IsRules(request.format)) {
    // No ONNX or C writer for regression students yet (a TreeEnsembleRegressor / LinearRegressor
    // export): refused before the rules check, so the message names the format's limit.
    return absl::FailedPreconditionError(absl::StrCat(
        "format: '", request.format_name,
        "' exports discrete-action students and PPO teachers only; job ", job.id, " distilled a ",
        StudentName(student), " student for continuous actions (", job.spec.distill().env_id(), ")",
        student == v1::STUDENT_TREE ? ", whose rules export as json, text and dot"
                                    : "; its coefficients are in the job's result"));
  }
  if (!HasRules(student)) {
    return absl::FailedPreconditionError(absl::StrCat(
        "id: job ", job.id, " distilled a ", StudentName(student),
        " student, which has no rules (only trees do; its coefficients are in the job's result)"));
  }
  absl::StatusOr<nlohmann::json> artifact = artifacts.Read(job.id);
  if (!artifact.ok()) return artifact.status();
  absl::StatusOr<students::RegressionTree> tree = students::RegressionTree::FromJson(*artifact);
  if (!tree.ok()) {
    return absl::DataLossError(absl::StrCat(
        "artifact of job ", job.id, " is not a valid regression tree: ", tree.status().message()));
  }
  return ExportedRules{.format = request.format_name,
                       .content = RenderRules(*tree, request.format)};
}

// A distill job of a discrete-action environment: a tree's rules, or a tree or logistic
// regression as a model file.
absl::StatusOr<ExportedRules> ClassifierExport(const JobRecord& job, const RulesRequest& request,
                                               const ArtifactStore& artifacts) {
  const v1::Student student = job.spec.distill().student();
  const bool rules = IsRules(request.format);
  if (!rules && student == v1::STUDENT_OBLIQUE) return ObliqueNotExported(job, request);
  if (rules && !HasRules(student)) {
    return absl::FailedPreconditionError(
        absl::StrCat("id: job ", job.id, " distilled a ", StudentName(student),
                     " student, which has no rules (only trees do; onnx and c export it)"));
  }
  if (!rules && student != v1::STUDENT_TREE && student != v1::STUDENT_LOGREG) {
    return absl::FailedPreconditionError(
        absl::StrCat("id: job ", job.id, " distilled a ", StudentName(student),
                     " student; onnx and c export trees and logistic regressions"));
  }
  absl::StatusOr<nlohmann::json> artifact = artifacts.Read(job.id);
  if (!artifact.ok()) return artifact.status();
  if (rules) {
    absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(*artifact);
    if (!tree.ok()) {
      return absl::DataLossError(absl::StrCat("artifact of job ", job.id,
                                              " is not a valid tree: ", tree.status().message()));
    }
    return ExportedRules{.format = request.format_name,
                         .content = RenderRules(*tree, request.format)};
  }
  const exports::ExportFormat format = request.format == RulesFormat::kOnnx
                                           ? exports::ExportFormat::kOnnx
                                           : exports::ExportFormat::kC;
  const std::string c_name =
      request.c_name.empty()
          ? exports::CName(absl::StrCat(job.spec.distill().env_id(), "_", StudentName(student)))
          : request.c_name;
  absl::StatusOr<std::unique_ptr<rl::Policy>> policy = students::PolicyFromJson(*artifact);
  absl::StatusOr<std::string> bytes =
      policy.ok() ? exports::ExportStudent(**policy, format, c_name) : policy.status();
  if (!bytes.ok()) return NotExportable(job.id, bytes.status());
  ExportedRules out{.format = request.format_name};
  (format == exports::ExportFormat::kOnnx ? out.data : out.content) = *std::move(bytes);
  return out;
}

}  // namespace

absl::StatusOr<RulesRequest> ParseRulesRequest(const std::string& id, const std::string& format,
                                               const std::string& c_name) {
  RulesRequest out;
  out.id = id;
  out.format_name = format.empty() ? "json" : format;
  const std::string& name = out.format_name;
  if (name == "json") {
    out.format = RulesFormat::kJson;
  } else if (name == "text") {
    out.format = RulesFormat::kText;
  } else if (name == "dot") {
    out.format = RulesFormat::kDot;
  } else if (absl::StatusOr<exports::ExportFormat> model = exports::ParseExportFormat(name);
             model.ok()) {
    out.format = *model == exports::ExportFormat::kOnnx ? RulesFormat::kOnnx : RulesFormat::kC;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("format: '", name, "' is not one of: json, text, dot, onnx, c"));
  }
  if (!c_name.empty()) {
    if (out.format != RulesFormat::kC) {
      return absl::InvalidArgumentError(
          absl::StrCat("c_name: only for format 'c', not '", name, "'"));
    }
    if (absl::Status s = exports::ValidateCName(c_name); !s.ok()) {
      return jobs::Prefixed("c_name", s);
    }
  }
  out.c_name = c_name;
  return out;
}

absl::StatusOr<ExportedRules> ExportRules(const RulesRequest& request, const JobLookup& lookup,
                                          const ArtifactStore& artifacts) {
  // onnx also names a teacher; any other answer for the id is the distill job's.
  if (request.format == RulesFormat::kOnnx) {
    absl::StatusOr<JobRecord> teacher = jobs::Reference(lookup, "id", request.id, {"train"});
    if (teacher.ok()) return TeacherOnnx(*teacher, artifacts);
    // A train job that has not succeeded (yet): its state, not "a distill job is needed".
    if (absl::IsFailedPrecondition(teacher.status())) return teacher.status();
  }
  absl::StatusOr<JobRecord> job = jobs::Reference(lookup, "id", request.id, {"distill"});
  if (!job.ok()) return job.status();
  if (jobs::IsContinuousEnv(job->spec.distill().env_id())) {
    return RegressionRules(*job, request, artifacts);
  }
  return ClassifierExport(*job, request, artifacts);
}

}  // namespace xrl::server
