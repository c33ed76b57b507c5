// Optional bearer-token authentication shared by xrl's services.
#ifndef XRL_SERVER_AUTH_H_
#define XRL_SERVER_AUTH_H_

#include <grpcpp/grpcpp.h>

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace xrl::server {

// Thread-safe (immutable). With no token every call is allowed.
class TokenAuth {
 public:
  TokenAuth() = default;
  // Reads the token from the first line of `path` as xrlctl does (util::ReadSecretFile). A file
  // that the group or others may read or write is refused (PermissionDeniedError naming the
  // chmod): a leaked token gives every RPC away.
  static absl::StatusOr<TokenAuth> FromFile(const std::string& path);

  bool enabled() const { return !token_.empty(); }
  // OK, or UNAUTHENTICATED unless the call carries "authorization: Bearer <token>".
  grpc::Status Check(const grpc::ServerContext* context) const;
  // True when `authorization` (an HTTP Authorization header's value; empty when absent) is
  // "Bearer <token>", or when no token is required. Its time depends on the token's length only,
  // never on the value or length of what was sent.
  bool Allows(std::string_view authorization) const;

 private:
  std::string token_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_AUTH_H_
