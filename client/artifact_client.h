// Client library for xrl.v1.ArtifactService, errors as absl::Status.
#ifndef XRL_CLIENT_ARTIFACT_CLIENT_H_
#define XRL_CLIENT_ARTIFACT_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <istream>
#include <memory>
#include <span>
#include <string>

#include "absl/status/statusor.h"
#include "xrl/v1/artifacts.grpc.pb.h"

namespace xrl::client {

// Largest artifact Download accepts by default.
inline constexpr size_t kMaxArtifactBytes = size_t{1} << 30;

// Thread-compatible; the channel may be shared.
class ArtifactClient {
 public:
  // As JobClient's.
  ArtifactClient(std::shared_ptr<grpc::Channel> channel, std::string address, int timeout_seconds,
                 std::string token = "");

  // Streams `csv` in 1 MiB chunks; returns the upload job.
  absl::StatusOr<v1::Job> UploadDataset(const std::string& env_id, const std::string& csv);
  // Streams what `in` holds, read 1 MiB at a time (never the whole file in memory): the server's
  // limit (RESOURCE_EXHAUSTED naming it, as soon as it is passed) is the only one. A read error
  // is InternalError naming `what`.
  absl::StatusOr<v1::Job> UploadDataset(const std::string& env_id, std::istream& in,
                                        const std::string& what);
  // Streams the ONNX model `onnx` in 1 MiB chunks, the first carrying `header`'s fields (its data
  // is ignored); returns the import job.
  absl::StatusOr<v1::Job> ImportTeacher(const v1::ImportTeacherChunk& header,
                                        const std::string& onnx);
  // `c_name`: the C function's name suffix for format "c" (empty: the server's default).
  absl::StatusOr<v1::GetRulesResponse> GetRules(const std::string& id, const std::string& format,
                                                const std::string& c_name = "");
  // The typed explanation of one decision.
  absl::StatusOr<v1::ExplainResponse> Explain(const std::string& id, std::span<const float> obs);
  // `action` < 0: do not ask whether the tree chooses an action in the box.
  absl::StatusOr<v1::QueryRegionsResponse> QueryRegions(const std::string& id,
                                                        const std::string& where, int action);
  // The whole artifact, reassembled from its chunks. ResourceExhaustedError, and the download
  // is abandoned, once it (or the size the server announces) exceeds `max_bytes`.
  absl::StatusOr<std::string> Download(const std::string& id, size_t max_bytes = kMaxArtifactBytes);

 private:
  void Prepare(grpc::ClientContext& context) const;

  std::unique_ptr<v1::ArtifactService::Stub> stub_;
  std::string address_;
  int timeout_seconds_;
  std::string token_;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_ARTIFACT_CLIENT_H_
