// The client side's one mapping from grpc::Status to absl::Status.
#ifndef XRL_CLIENT_GRPC_STATUS_H_
#define XRL_CLIENT_GRPC_STATUS_H_

#include <grpcpp/support/status.h>

#include <string>

#include "absl/status/status.h"

namespace xrl::client {

// Same code and message; UNAVAILABLE says which server could not be reached.
absl::Status FromGrpcStatus(const grpc::Status& status, const std::string& address);

}  // namespace xrl::client

#endif  // XRL_CLIENT_GRPC_STATUS_H_
