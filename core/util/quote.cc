#include "core/util/quote.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace xrl::util {

std::string Quote(absl::string_view text, size_t max_bytes) {
  const bool cut = text.size() > max_bytes;
  const absl::string_view shown = cut ? text.substr(0, max_bytes) : text;
  std::string out = "'";
  for (const char c : shown) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      absl::StrAppendFormat(&out, "\\x%02x", u);
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  if (cut) absl::StrAppend(&out, "... (", text.size(), " bytes)");
  return out;
}

std::string Truncate(absl::string_view message, size_t max_bytes) {
  if (message.size() <= max_bytes) return std::string(message);
  return absl::StrCat(message.substr(0, max_bytes), " ... (message of ", message.size(),
                      " bytes truncated)");
}

}  // namespace xrl::util
