// Standard base64 (RFC 4648, with padding), for data: URIs and JSON bundles of binary files.
#ifndef XRL_CORE_UTIL_BASE64_H_
#define XRL_CORE_UTIL_BASE64_H_

#include <string>

#include "absl/status/statusor.h"

namespace xrl::util {

std::string Base64Encode(const std::string& bytes);
// InvalidArgumentError for characters outside the alphabet or a length not a multiple of 4.
absl::StatusOr<std::string> Base64Decode(const std::string& text);

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_BASE64_H_
