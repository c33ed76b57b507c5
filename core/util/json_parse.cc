#include "core/util/json_parse.h"

#include <string>

#include "absl/strings/str_cat.h"

namespace xrl::util {
namespace {

// The byte offset of the first array or object opened deeper than `limit`, or npos. Strings are
// skipped with their escapes, so brackets inside them do not count; malformed text is left for
// the parser to report.
size_t FirstTooDeep(absl::string_view text, int limit) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > limit) return i;
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return absl::string_view::npos;
}

}  // namespace

absl::StatusOr<nlohmann::json> ParseJson(absl::string_view text, absl::string_view what,
                                         const JsonLimits& limits) {
  if (text.size() > limits.max_bytes) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": JSON text of ", text.size(),
                                                   " bytes exceeds the limit of ", limits.max_bytes,
                                                   " bytes"));
  }
  if (const size_t at = FirstTooDeep(text, limits.max_depth); at != absl::string_view::npos) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": JSON nested deeper than ",
                                                   limits.max_depth, " levels (at byte ", at, ")"));
  }
  try {
    return nlohmann::json::parse(text.data(), text.data() + text.size());
  } catch (const nlohmann::json::exception& e) {
    // nlohmann's message names the byte and the token; it never echoes more than one token.
    std::string message = e.what();
    if (message.size() > 200) message.resize(200);
    return absl::InvalidArgumentError(absl::StrCat(what, ": not JSON: ", message));
  }
}

}  // namespace xrl::util
