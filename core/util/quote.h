// User text echoed in an error message, bounded: a message must never grow with the input that
// caused it (a 4 MB field would otherwise come back as a 4 MB error, or exceed gRPC's metadata
// limit and arrive as an unrelated RESOURCE_EXHAUSTED).
#ifndef XRL_CORE_UTIL_QUOTE_H_
#define XRL_CORE_UTIL_QUOTE_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"

namespace xrl::util {

// `text` in single quotes with control and non-ASCII bytes as \xHH; past `max_bytes` of input it
// is cut and the total size said: 'abcdef...' (1048576 bytes). Thread-safe.
std::string Quote(absl::string_view text, size_t max_bytes = 64);

// `message` itself when it has at most `max_bytes` bytes; else its first bytes and
// " ... (message of N bytes truncated)".
std::string Truncate(absl::string_view message, size_t max_bytes);

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_QUOTE_H_
