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
  // Reads the token from the first line of `path` (surrounding whitespace removed; must not be
  // empty).
  static absl::StatusOr<TokenAuth> FromFile(const std::string& path);

  bool enabled() const { return !token_.empty(); }
  // OK, or UNAUTHENTICATED unless the call carries "authorization: Bearer <token>".
  grpc::Status Check(const grpc::ServerContext* context) const;
  // True when `authorization` (an HTTP Authorization header's value; empty when absent) is
  // "Bearer <token>", or when no token is required. Constant time in the token's length.
  bool Allows(std::string_view authorization) const;

 private:
  std::string token_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_AUTH_H_
