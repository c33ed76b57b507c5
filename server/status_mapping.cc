#include "server/status_mapping.h"

#include <string>

#include "core/util/quote.h"

namespace xrl::server {

namespace {
constexpr size_t kMaxStatusMessageBytes = 2048;
}  // namespace

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  // absl::StatusCode and grpc::StatusCode both use google.rpc.Code's values 1..16.
  const int code = static_cast<int>(status.code());
  const grpc::StatusCode grpc_code =
      (code >= 1 && code <= 16) ? static_cast<grpc::StatusCode>(code) : grpc::StatusCode::UNKNOWN;
  // The message travels as grpc-message metadata (8 KiB limit by default); a message that grew
  // with hostile input is cut here rather than turned into RESOURCE_EXHAUSTED by the transport.
  return grpc::Status(grpc_code, util::Truncate(status.message(), kMaxStatusMessageBytes));
}

}  // namespace xrl::server
