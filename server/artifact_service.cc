#include "server/artifact_service.h"

#include <functional>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/export/onnx_policy.h"
#include "server/csv_row_counter.h"
#include "server/model_explanation.h"
#include "server/proto_convert.h"
#include "server/rules_export.h"
#include "server/status_mapping.h"
#include "server/upload_job.h"

namespace xrl::server {
namespace {

// What an upload stream carried: its first chunk (data cleared) and every chunk's data, in order.
template <typename Chunk>
struct Received {
  Chunk first;
  std::string data;
};

// Reads an upload stream, the one body both upload RPCs share. The first chunk's env_id is checked
// before any data is kept (an unknown one costs no buffering); each chunk passes the upload byte
// limit and `admit(received, chunk_data)` before it is kept, so a stream past a limit stops at the
// chunk that passes it. INVALID_ARGUMENT "env_id: required" for an empty stream.
template <typename Chunk>
absl::StatusOr<Received<Chunk>> Receive(
    grpc::ServerReader<Chunk>* reader, const AdmissionLimits& limits,
    const std::function<absl::Status(int64_t received, const std::string& data)>& admit) {
  Received<Chunk> out;
  Chunk chunk;
  bool first = true;
  while (reader->Read(&chunk)) {
    if (first) {
      if (absl::Status s = CheckUploadEnvId(chunk.env_id()); !s.ok()) return s;
    }
    const int64_t received = static_cast<int64_t>(out.data.size() + chunk.data().size());
    if (absl::Status s = AdmitUploadBytes("data", received, limits); !s.ok()) return s;
    if (absl::Status s = admit(received, chunk.data()); !s.ok()) return s;
    out.data += chunk.data();
    if (first) {
      out.first = chunk;
      out.first.clear_data();
    }
    first = false;
  }
  if (first) return absl::InvalidArgumentError("env_id: required");
  return out;
}

}  // namespace

JobLookup ArtifactServiceImpl::Lookup(bool full) const {
  return [this, full](const std::string& id) { return jobs_->Get(id, full); };
}

grpc::Status ArtifactServiceImpl::Store(const absl::StatusOr<UploadJob>& upload,
                                        xrl::v1::Job* response) {
  if (!upload.ok()) return ToGrpcStatus(upload.status());
  absl::StatusOr<JobRecord> job = jobs_->AddFinished(upload->spec, upload->output);
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, /*full=*/true, response);
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::UploadDataset(
    grpc::ServerContext* context, grpc::ServerReader<xrl::v1::UploadDatasetChunk>* reader,
    xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  // Rows are counted as they arrive: an upload past --max-dataset-rows stops at its chunk, before
  // the rest is buffered or parsed.
  CsvRowCounter rows;
  absl::StatusOr<Received<xrl::v1::UploadDatasetChunk>> in =
      Receive(reader, limits_, [&](int64_t, const std::string& data) {
        rows.Add(data);
        return AdmitUploadRows("data", rows.rows(), limits_);
      });
  if (!in.ok()) return ToGrpcStatus(in.status());
  return Store(DatasetUploadJob(in->first.env_id(), in->data, limits_), response);
}

grpc::Status ArtifactServiceImpl::ImportTeacher(
    grpc::ServerContext* context, grpc::ServerReader<xrl::v1::ImportTeacherChunk>* reader,
    xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<Received<xrl::v1::ImportTeacherChunk>> in =
      Receive(reader, limits_, [](int64_t received, const std::string&) {
        if (received <= exports::kMaxOnnxPolicyBytes) return absl::OkStatus();
        return absl::ResourceExhaustedError(
            absl::StrCat("data: the model exceeds ", exports::kMaxOnnxPolicyBytes >> 20, " MiB"));
      });
  if (!in.ok()) return ToGrpcStatus(in.status());
  return Store(TeacherImportJob(in->first, in->data), response);
}

grpc::Status ArtifactServiceImpl::GetRules(grpc::ServerContext* context,
                                           const xrl::v1::GetRulesRequest* request,
                                           xrl::v1::GetRulesResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<RulesRequest> parsed =
      ParseRulesRequest(request->id(), request->format(), request->c_name());
  if (!parsed.ok()) return ToGrpcStatus(parsed.status());
  absl::StatusOr<ExportedRules> rules = ExportRules(*parsed, Lookup(/*full=*/false), *artifacts_);
  if (!rules.ok()) return ToGrpcStatus(rules.status());
  response->set_format(rules->format);
  response->set_content(std::move(rules->content));
  response->set_data(std::move(rules->data));
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::Explain(grpc::ServerContext* context,
                                          const xrl::v1::ExplainRequest* request,
                                          xrl::v1::ExplainResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  const std::vector<float> obs(request->observation().begin(), request->observation().end());
  absl::StatusOr<xrl::v1::Explanation> explanation =
      ExplainJobDecision(request->id(), obs, Lookup(/*full=*/true), *artifacts_);
  if (!explanation.ok()) return ToGrpcStatus(explanation.status());
  *response->mutable_explanation() = *std::move(explanation);
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::QueryRegions(grpc::ServerContext* context,
                                               const xrl::v1::QueryRegionsRequest* request,
                                               xrl::v1::QueryRegionsResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  const std::optional<int> action =
      request->has_action() ? std::optional<int>(request->action()) : std::nullopt;
  absl::StatusOr<xrl::v1::QueryRegionsResponse> regions =
      QueryJobRegions(request->id(), request->where(), action, Lookup(/*full=*/false), *artifacts_);
  if (!regions.ok()) return ToGrpcStatus(regions.status());
  *response = *std::move(regions);
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::DownloadArtifact(
    grpc::ServerContext* context, const xrl::v1::DownloadArtifactRequest* request,
    grpc::ServerWriter<xrl::v1::ArtifactChunk>* writer) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id(), /*full=*/false);
  if (!job.ok()) return ToGrpcStatus(job.status());
  absl::StatusOr<int64_t> total = artifacts_->Size(request->id());
  if (total.status().code() == absl::StatusCode::kNotFound) {
    return ToGrpcStatus(
        absl::NotFoundError(absl::StrCat("id: job ", request->id(), " (", JobKindName(job->kind),
                                         ", ", JobStateName(job->state), ") has no artifact")));
  }
  if (!total.ok()) return ToGrpcStatus(total.status());
  // Streamed in chunks: the server never holds a whole artifact for a download.
  constexpr int64_t kChunk = 1 << 20;
  int64_t sent = 0;
  do {
    if (context->IsCancelled()) break;
    absl::StatusOr<std::string> data = artifacts_->ReadRange(request->id(), sent, kChunk);
    if (!data.ok()) return ToGrpcStatus(data.status());
    if (data->empty() && sent > 0) break;
    xrl::v1::ArtifactChunk chunk;
    if (sent == 0) chunk.set_total_size(*total);
    sent += static_cast<int64_t>(data->size());
    const bool last = data->empty();
    *chunk.mutable_data() = *std::move(data);
    if (!writer->Write(chunk) || last) break;
  } while (sent < *total);
  return grpc::Status::OK;
}

}  // namespace xrl::server
