#include "client/artifact_client.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "client/grpc_status.h"

namespace xrl::client {

ArtifactClient::ArtifactClient(std::shared_ptr<grpc::Channel> channel, std::string address,
                               int timeout_seconds, std::string token)
    : stub_(v1::ArtifactService::NewStub(channel)),
      address_(std::move(address)),
      timeout_seconds_(timeout_seconds),
      token_(std::move(token)) {}

void ArtifactClient::Prepare(grpc::ClientContext& context) const {
  if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(timeout_seconds_));
}

absl::StatusOr<v1::Job> ArtifactClient::UploadDataset(const std::string& env_id,
                                                      const std::string& csv) {
  grpc::ClientContext context;
  Prepare(context);
  v1::Job job;
  std::unique_ptr<grpc::ClientWriter<v1::UploadDatasetChunk>> writer =
      stub_->UploadDataset(&context, &job);
  constexpr size_t kChunk = 1 << 20;
  for (size_t offset = 0; offset == 0 || offset < csv.size(); offset += kChunk) {
    v1::UploadDatasetChunk chunk;
    if (offset == 0) chunk.set_env_id(env_id);
    chunk.set_data(csv.substr(offset, kChunk));
    if (!writer->Write(chunk)) break;  // the server ended the call; Finish says why
    if (csv.empty()) break;
  }
  writer->WritesDone();
  if (absl::Status s = FromGrpcStatus(writer->Finish(), address_); !s.ok()) return s;
  return job;
}

absl::StatusOr<v1::Job> ArtifactClient::UploadDataset(const std::string& env_id, std::istream& in,
                                                      const std::string& what) {
  grpc::ClientContext context;
  Prepare(context);
  v1::Job job;
  std::unique_ptr<grpc::ClientWriter<v1::UploadDatasetChunk>> writer =
      stub_->UploadDataset(&context, &job);
  constexpr size_t kChunk = 1 << 20;
  std::string buffer(kChunk, '\0');
  bool first = true;
  bool read_error = false;
  while (true) {
    in.read(buffer.data(), static_cast<std::streamsize>(kChunk));
    const size_t got = static_cast<size_t>(in.gcount());
    if (in.bad()) {
      read_error = true;
      break;
    }
    if (got == 0 && !first) break;
    v1::UploadDatasetChunk chunk;
    if (first) chunk.set_env_id(env_id);
    first = false;
    chunk.set_data(buffer.data(), got);
    if (!writer->Write(chunk)) break;  // the server ended the call; Finish says why
    if (got < kChunk) break;
  }
  if (read_error) {
    context.TryCancel();
    writer->Finish();
    return absl::InternalError(absl::StrCat("cannot read ", what));
  }
  writer->WritesDone();
  if (absl::Status s = FromGrpcStatus(writer->Finish(), address_); !s.ok()) return s;
  return job;
}

absl::StatusOr<v1::Job> ArtifactClient::ImportTeacher(const v1::ImportTeacherChunk& header,
                                                      const std::string& onnx) {
  grpc::ClientContext context;
  Prepare(context);
  v1::Job job;
  std::unique_ptr<grpc::ClientWriter<v1::ImportTeacherChunk>> writer =
      stub_->ImportTeacher(&context, &job);
  constexpr size_t kChunk = 1 << 20;
  for (size_t offset = 0; offset == 0 || offset < onnx.size(); offset += kChunk) {
    v1::ImportTeacherChunk chunk;
    if (offset == 0) chunk = header;
    chunk.set_data(onnx.substr(offset, kChunk));
    if (!writer->Write(chunk)) break;  // the server ended the call; Finish says why
    if (onnx.empty()) break;
  }
  writer->WritesDone();
  if (absl::Status s = FromGrpcStatus(writer->Finish(), address_); !s.ok()) return s;
  return job;
}

absl::StatusOr<v1::GetRulesResponse> ArtifactClient::GetRules(const std::string& id,
                                                              const std::string& format,
                                                              const std::string& c_name) {
  grpc::ClientContext context;
  Prepare(context);
  v1::GetRulesRequest request;
  request.set_id(id);
  request.set_format(format);
  request.set_c_name(c_name);
  v1::GetRulesResponse response;
  if (absl::Status s = FromGrpcStatus(stub_->GetRules(&context, request, &response), address_);
      !s.ok()) {
    return s;
  }
  return response;
}

absl::StatusOr<v1::ExplainResponse> ArtifactClient::Explain(const std::string& id,
                                                            std::span<const float> obs) {
  grpc::ClientContext context;
  Prepare(context);
  v1::ExplainRequest request;
  request.set_id(id);
  for (float v : obs) request.add_observation(v);
  v1::ExplainResponse response;
  if (absl::Status s = FromGrpcStatus(stub_->Explain(&context, request, &response), address_);
      !s.ok()) {
    return s;
  }
  return response;
}

absl::StatusOr<v1::QueryRegionsResponse> ArtifactClient::QueryRegions(const std::string& id,
                                                                      const std::string& where,
                                                                      int action) {
  grpc::ClientContext context;
  Prepare(context);
  v1::QueryRegionsRequest request;
  request.set_id(id);
  request.set_where(where);
  if (action >= 0) request.set_action(action);
  v1::QueryRegionsResponse response;
  if (absl::Status s = FromGrpcStatus(stub_->QueryRegions(&context, request, &response), address_);
      !s.ok()) {
    return s;
  }
  return response;
}

absl::StatusOr<std::string> ArtifactClient::Download(const std::string& id, size_t max_bytes) {
  grpc::ClientContext context;
  Prepare(context);
  v1::DownloadArtifactRequest request;
  request.set_id(id);
  std::unique_ptr<grpc::ClientReader<v1::ArtifactChunk>> reader =
      stub_->DownloadArtifact(&context, request);
  std::string bytes;
  v1::ArtifactChunk chunk;
  int64_t total = -1;
  const absl::Status too_large = absl::ResourceExhaustedError(
      absl::StrCat("artifact ", id, " is larger than ", max_bytes, " bytes"));
  while (reader->Read(&chunk)) {
    if (total < 0) total = chunk.total_size();
    if (static_cast<uint64_t>(total) > max_bytes ||
        bytes.size() + chunk.data().size() > max_bytes) {
      context.TryCancel();
      (void)reader->Finish();
      return too_large;
    }
    bytes += chunk.data();
  }
  if (absl::Status s = FromGrpcStatus(reader->Finish(), address_); !s.ok()) return s;
  if (total >= 0 && static_cast<int64_t>(bytes.size()) != total) {
    return absl::DataLossError("download ended early");
  }
  return bytes;
}

}  // namespace xrl::client
