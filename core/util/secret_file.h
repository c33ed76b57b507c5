// Reading a secret (a bearer token) from a file, the same way in xrld and xrlctl, so one file
// always means one token on both sides.
#ifndef XRL_CORE_UTIL_SECRET_FILE_H_
#define XRL_CORE_UTIL_SECRET_FILE_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace xrl::util {

struct SecretFile {
  // The first line of the file without surrounding ASCII whitespace; never empty.
  std::string secret;
  // True when the group or others may read or write the file (its mode has bits in 077).
  bool exposed = false;
  // The file's permission bits, e.g. 0644.
  unsigned mode = 0;
};

// Reads `path` (at most 64 KiB). Errors name `flag` ("--auth-token-file '/x/t': ..."): a missing
// or unreadable file, one larger than 64 KiB, or an empty first line.
absl::StatusOr<SecretFile> ReadSecretFile(const std::string& path, absl::string_view flag);

// "--auth-token-file '/x/t' is readable by others (mode 0644): run chmod 600 '/x/t'".
std::string ExposedSecretMessage(const std::string& path, absl::string_view flag, unsigned mode);

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_SECRET_FILE_H_
