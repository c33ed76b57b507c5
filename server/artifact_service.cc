#include "server/artifact_service.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "core/data/dataset_io.h"
#include "core/explain/decision_explanation.h"
#include "core/explain/tree_export.h"
#include "core/students/decision_tree.h"
#include "core/students/policy_file.h"
#include "core/util/file_io.h"
#include "server/job_service.h"
#include "server/status_mapping.h"

namespace xrl::server {

absl::StatusOr<nlohmann::json> ArtifactServiceImpl::ArtifactOf(
    const std::string& id, std::initializer_list<const char*> kinds) const {
  absl::StatusOr<JobRecord> job = jobs_->Get(id);
  if (!job.ok()) return job.status();
  bool kind_ok = false;
  for (const char* k : kinds) kind_ok = kind_ok || job->kind == k;
  if (!kind_ok) {
    return absl::InvalidArgumentError(
        absl::StrCat("id: job ", id, " is a ", job->kind, " job, which has no such artifact"));
  }
  if (job->state != JobState::kSucceeded) {
    return absl::FailedPreconditionError(
        absl::StrCat("id: job ", id, " is ", JobStateName(job->state), "; it must have SUCCEEDED"));
  }
  return artifacts_->Read(id);
}

grpc::Status ArtifactServiceImpl::UploadDataset(
    grpc::ServerContext* context, grpc::ServerReader<xrl::v1::UploadDatasetChunk>* reader,
    xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  xrl::v1::UploadDatasetChunk chunk;
  std::string env_id;
  std::string csv;
  bool first = true;
  while (reader->Read(&chunk)) {
    if (first) env_id = chunk.env_id();
    first = false;
    if (static_cast<int64_t>(csv.size() + chunk.data().size()) > kMaxUploadBytes) {
      return ToGrpcStatus(absl::ResourceExhaustedError(
          absl::StrCat("upload exceeds ", kMaxUploadBytes >> 20, " MiB")));
    }
    csv += chunk.data();
  }
  if (env_id.empty()) return ToGrpcStatus(absl::InvalidArgumentError("env_id: required"));
  absl::StatusOr<data::Dataset> d = data::ParseCsv(csv, env_id);
  if (!d.ok()) return ToGrpcStatus(d.status());
  absl::StatusOr<JobRecord> job = jobs_->AddFinished(
      "upload", {{"env_id", env_id}, {"rows", d->size()}},
      [&](const std::string& id) -> absl::StatusOr<nlohmann::json> {
        if (absl::Status s = artifacts_->Write(id, data::DatasetToJson(*d)); !s.ok()) return s;
        return nlohmann::json{
            {"dataset", id}, {"rows", d->size()}, {"class_counts", d->ClassCounts()}};
      });
  if (!job.ok()) return ToGrpcStatus(job.status());
  return GetJobProto(*job, response);
}

grpc::Status ArtifactServiceImpl::GetRules(grpc::ServerContext* context,
                                           const xrl::v1::GetRulesRequest* request,
                                           xrl::v1::GetRulesResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  const std::string format = request->format().empty() ? "json" : request->format();
  if (format != "json" && format != "text" && format != "dot") {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("format = '", format, "' is not one of: json, text, dot")));
  }
  absl::StatusOr<nlohmann::json> artifact = ArtifactOf(request->id(), {"distill"});
  if (!artifact.ok()) return ToGrpcStatus(artifact.status());
  absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(*artifact);
  if (!tree.ok()) {
    return ToGrpcStatus(absl::FailedPreconditionError(absl::StrCat(
        "id: job ", request->id(), " distilled a student without rules (not a tree)")));
  }
  response->set_format(format);
  if (format == "json") response->set_content(explain::TreeRulesJson(*tree).dump(2));
  if (format == "text") response->set_content(explain::TreeRulesText(*tree, 6, true));
  if (format == "dot") response->set_content(explain::TreeDot(*tree));
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::Explain(grpc::ServerContext* context,
                                          const xrl::v1::ExplainRequest* request,
                                          xrl::v1::ExplainResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<nlohmann::json> artifact = ArtifactOf(request->id(), {"train", "distill"});
  if (!artifact.ok()) return ToGrpcStatus(artifact.status());
  absl::StatusOr<std::unique_ptr<rl::Policy>> policy = students::PolicyFromJson(*artifact);
  if (!policy.ok()) return ToGrpcStatus(policy.status());
  const std::vector<float> obs(request->observation().begin(), request->observation().end());
  absl::StatusOr<nlohmann::json> explanation = explain::ExplainDecision(**policy, obs);
  if (!explanation.ok()) {
    return ToGrpcStatus(
        absl::Status(explanation.status().code(),
                     absl::StrCat("observation: ", explanation.status().message())));
  }
  response->set_explanation_json(explanation->dump());
  response->set_action((*explanation)["action"].get<int>());
  response->set_action_name((*explanation)["action_name"].get<std::string>());
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::DownloadArtifact(
    grpc::ServerContext* context, const xrl::v1::DownloadArtifactRequest* request,
    grpc::ServerWriter<xrl::v1::ArtifactChunk>* writer) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  absl::StatusOr<std::string> path = artifacts_->PathFor(request->id());
  if (!path.ok()) return ToGrpcStatus(path.status());
  absl::StatusOr<std::string> bytes = util::ReadFile(*path);
  if (!bytes.ok()) {
    return ToGrpcStatus(
        absl::NotFoundError(absl::StrCat("id: job ", request->id(), " (", job->kind, ", ",
                                         JobStateName(job->state), ") has no artifact")));
  }
  constexpr size_t kChunk = 1 << 20;
  for (size_t offset = 0; offset == 0 || offset < bytes->size(); offset += kChunk) {
    if (context->IsCancelled()) break;
    xrl::v1::ArtifactChunk chunk;
    if (offset == 0) chunk.set_total_size(static_cast<int64_t>(bytes->size()));
    chunk.set_data(bytes->substr(offset, kChunk));
    if (!writer->Write(chunk)) break;
    if (bytes->empty()) break;
  }
  return grpc::Status::OK;
}

}  // namespace xrl::server
