// The one place where core's absl::Status becomes a grpc::Status.
#ifndef XRL_SERVER_STATUS_MAPPING_H_
#define XRL_SERVER_STATUS_MAPPING_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace xrl::server {

// Same code (the two enums share the canonical numbering) and message.
grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace xrl::server

#endif  // XRL_SERVER_STATUS_MAPPING_H_
