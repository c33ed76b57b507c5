// The one way xrl turns outside text into JSON: bounded in size and nesting depth, never throwing.
// Files on disk, artifacts read back from a store, replay lines and report bundles all come
// through here, so a hostile document gets the same clear refusal everywhere.
#ifndef XRL_CORE_UTIL_JSON_PARSE_H_
#define XRL_CORE_UTIL_JSON_PARSE_H_

#include <cstddef>
#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace xrl::util {

struct JsonLimits {
  // Deepest nesting of arrays and objects accepted. Every document xrl writes stays below 8;
  // nlohmann's recursive members (dump, copy, comparison) are safe far beyond this.
  int max_depth = 64;
  // Largest text accepted, bytes. A 10,000-step dataset is about 1 MB; datasets up to the server's
  // row limit fit in the default.
  size_t max_bytes = size_t{1} << 30;
};

// Parses `text` as one JSON document. Errors are InvalidArgumentError naming `what` (a file name,
// "artifact of job 'j-1'", "line 3") and the problem: "<what>: not JSON: syntax error at byte 17
// ...", "<what>: JSON nested deeper than 64 levels (at byte 70)", "<what>: JSON text of N bytes
// exceeds the limit of M bytes". Thread-safe.
absl::StatusOr<nlohmann::json> ParseJson(absl::string_view text, absl::string_view what,
                                         const JsonLimits& limits = {});

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_JSON_PARSE_H_
