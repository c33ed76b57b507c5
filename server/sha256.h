// SHA-256 digests of artifacts (OpenSSL's libcrypto, which gRPC already brings).
#ifndef XRL_SERVER_SHA256_H_
#define XRL_SERVER_SHA256_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace xrl::server {

// Lowercase hex digest (64 characters) of `bytes`.
std::string Sha256Hex(absl::string_view bytes);

// The digest of the file at `path`, read in 1 MiB pieces (never whole). INTERNAL when it cannot
// be read.
absl::StatusOr<std::string> Sha256HexOfFile(const std::string& path);

}  // namespace xrl::server

#endif  // XRL_SERVER_SHA256_H_
